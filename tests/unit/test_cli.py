"""The command line's table of commands: every sub-command has a handler, and each handler imports."""

from __future__ import annotations

import argparse
import importlib

from game.cli import HANDLERS, build_parser


def test_every_command_has_a_handler_that_imports() -> None:
    parser = build_parser()
    commands = set(next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices)
    assert commands == set(HANDLERS)
    for module, name in HANDLERS.values():
        assert callable(getattr(importlib.import_module(module), name))
