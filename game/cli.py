"""Command line: play (default), solo, songs, demo and the tool commands, one module each in ``game.commands``.
``run_game.py`` only calls :func:`main`."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import os
import pkgutil
import sys
from types import ModuleType

from game.cli_args import Parser

__all__ = ["HANDLERS", "OFFSCREEN_COMMANDS", "build_parser", "command_modules", "main"]


def command_modules() -> list[ModuleType]:
    """Every module of ``game.commands``, in help order. Each names its sub-commands and handlers (``COMMANDS``),
    those that never open a window (``OFFSCREEN``), and adds its parsers (``register``): adding a command is
    adding one module there. The modules import only argument types at their top; their work when it runs."""
    import game.commands as package

    found = [importlib.import_module(f"{package.__name__}.{m.name}") for m in pkgutil.iter_modules(package.__path__)]
    return sorted(found, key=lambda module: (getattr(module, "ORDER", 100), module.__name__))


_MODULES = command_modules()
# command -> (module, function): the handler of every sub-command
HANDLERS = {name: (module.__name__, handler) for module in _MODULES for name, handler in module.COMMANDS.items()}
OFFSCREEN_COMMANDS = frozenset().union(*(getattr(module, "OFFSCREEN", ()) for module in _MODULES))


def build_parser() -> argparse.ArgumentParser:
    """The whole command line: one sub-parser per command, added by its module."""
    parser = Parser(prog="cam2dance", description="Cam2Dance, an open-source dance game.")
    sub = parser.add_subparsers(dest="command")
    for module in _MODULES:
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``run_game.py`` and the ``cam2dance`` command."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    argv = list(sys.argv[1:] if argv is None else argv)
    _safe_streams()
    parser = build_parser()
    if not argv or argv[0].startswith("-") and argv[0] not in ("-h", "--help"):
        argv.insert(0, "play")
    args = parser.parse_args(argv)
    try:
        return _dispatch(args)
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading: not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def _safe_streams() -> None:
    """Printing never fails on a character the console cannot show (a name in undecodable bytes from argv or
    a file system: a lone surrogate); it is written escaped instead."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(AttributeError, ValueError, io.UnsupportedOperation):
            stream.reconfigure(errors="backslashreplace")


def _dispatch(args: argparse.Namespace) -> int:
    """Run the chosen sub-command."""
    command = args.command
    if getattr(args, "headless", False) or command in OFFSCREEN_COMMANDS:
        os.environ["SDL_VIDEODRIVER"] = "offscreen"
    if os.environ.get("SDL_VIDEODRIVER") == "offscreen":
        # SDL's offscreen driver makes EGL contexts, and these commands may import OpenGL before their window is
        # made: PyOpenGL must pick EGL before its first import, whatever the environment says. A window's
        # command picks its platform from the driver SDL takes (game.render.display).
        os.environ["PYOPENGL_PLATFORM"] = "egl"
    module, name = HANDLERS[command]
    return getattr(importlib.import_module(module), name)(args)
