"""The command line's parser class and the ``type=`` checks of its options, built on :mod:`game.numeric`.

Every parser of the game is a :class:`Parser`: no prefix matching (``--song`` is not ``--songs-dir``) and a bad
argument is one line on stderr and exit status 2, never a usage dump or a traceback. Every option value is
checked here, when it is parsed, so a bad one stops a command before it starts any work: numbers finite and in
range, output files and folders writable, input files regular files that exist.
"""

from __future__ import annotations

import argparse
import errno
import math
import os
import stat
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import NoReturn

from game.messages import quoted
from game.numeric import NumberError, bounded_int, parse_finite

__all__ = ["Parser", "Number", "Integer", "Size", "path_arg", "input_file", "output_file", "output_dir", "say"]

MAX_WORD = 80  # a longer word of an error line (an unknown 5000-character option) is cut
MAX_INT_TEXT = 20  # digits an integer option may have (a 400-digit int is never a frame count)


class Parser(argparse.ArgumentParser):
    """An ArgumentParser without abbreviations whose errors are one line; sub-parsers are made of this class."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        """One line, ``<prog>: error: <message>``, and exit status 2."""
        line = " ".join(word if len(word) <= MAX_WORD else f"{word[:MAX_WORD - 3]}..." for word in str(message).split())
        self.exit(2, f"{self.prog}: error: {line} (see {self.prog} --help)\n")


def _bad(problem: str) -> argparse.ArgumentTypeError:
    return argparse.ArgumentTypeError(problem)


@dataclass(frozen=True)
class Number:
    """A ``type=`` for a finite float in [lo, hi] (``(lo, hi]`` with ``open_lo``)."""

    lo: float = -math.inf
    hi: float = math.inf
    open_lo: bool = False

    def __call__(self, text: str) -> float:
        try:
            return parse_finite(text, self.lo, self.hi, open_lo=self.open_lo)
        except NumberError as exc:
            raise _bad(str(exc)) from None


@dataclass(frozen=True)
class Integer:
    """A ``type=`` for an int in [lo, hi] written in decimal."""

    lo: int
    hi: int

    def __call__(self, text: str) -> int:
        cleaned = text.strip()
        if len(cleaned) > MAX_INT_TEXT or not cleaned.isascii() or not cleaned.lstrip("+-").isdigit():
            raise _bad(f"must be an integer in [{self.lo}, {self.hi}], got {quoted(text)}")
        try:
            return bounded_int(int(cleaned), self.lo, self.hi)
        except NumberError as exc:
            raise _bad(str(exc)) from None


@dataclass(frozen=True)
class Size:
    """A ``type=`` for ``WxH``, each side in [lo, hi]."""

    lo: int = 16
    hi: int = 16384

    def __call__(self, text: str) -> tuple[int, int]:
        parts = text.lower().split("x")
        side = Integer(self.lo, self.hi)
        try:
            if len(parts) != 2:
                raise _bad("")
            return side(parts[0]), side(parts[1])
        except argparse.ArgumentTypeError:
            raise _bad(f"size must be WxH (e.g. 1280x720) with each side in [{self.lo}, {self.hi}], "
                       f"not {quoted(text)}") from None


def path_arg(text: str) -> Path:
    """A ``type=`` for any path: not empty, no NUL, encodable for the file system, not too long to stat."""
    if not text:
        raise _bad("the path is empty")
    try:
        raw = os.fsencode(text)
    except UnicodeError:
        raise _bad(f"{quoted(text)} cannot be a file name on this system") from None
    if b"\0" in raw:
        raise _bad(f"{quoted(text)} holds a NUL character")
    found = Path(text)
    try:
        found.stat()
    except OSError as exc:  # missing is fine here; a name too long or a symlink loop is not
        if exc.errno not in (errno.ENOENT, errno.ENOTDIR, errno.EACCES):
            raise _bad(f"{quoted(text)}: {exc.strerror or exc}") from None
    return found


def input_file(text: str) -> Path:
    """A ``type=`` for a file to read: it exists and is a regular file (not a folder, FIFO or device)."""
    found = path_arg(text)
    try:
        mode = found.stat().st_mode
    except (FileNotFoundError, NotADirectoryError):
        raise _bad(f"{quoted(text)} not found") from None
    except OSError as exc:
        raise _bad(f"{quoted(text)}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(mode):
        raise _bad(f"{quoted(text)} is not a regular file")
    if not os.access(found, os.R_OK):
        raise _bad(f"{quoted(text)} cannot be read")
    return found


def _writable_dir(folder: Path, text: str) -> None:
    if not folder.is_dir():
        raise _bad(f"{quoted(text)}: {folder} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise _bad(f"{quoted(text)}: folder {folder} cannot be written")


def output_file(text: str) -> Path:
    """A ``type=`` for a file to write: its folder exists and is writable; the file, if there, is a regular one."""
    found = path_arg(text)
    if found.exists() or found.is_symlink():
        try:
            mode = found.stat().st_mode
        except OSError as exc:
            raise _bad(f"{quoted(text)}: {exc.strerror or exc}") from None
        if not stat.S_ISREG(mode):
            raise _bad(f"{quoted(text)} exists and is not a regular file")
    parent = found.parent
    if not parent.exists():
        raise _bad(f"{quoted(text)}: folder {parent} does not exist")
    _writable_dir(parent, text)
    return found


def output_dir(text: str) -> Path:
    """A ``type=`` for a folder to write into: a writable folder, or one that can be made under a writable one."""
    found = path_arg(text)
    ancestor = found
    while not ancestor.exists() and ancestor != ancestor.parent:
        if ancestor.is_symlink():  # a dangling link: mkdir would fail
            raise _bad(f"{quoted(text)}: {ancestor} is a broken link")
        ancestor = ancestor.parent
    _writable_dir(ancestor, text)
    return found


def folder_argument(prog: str, default: Path, argv: list[str] | None = None) -> Path:
    """The one optional argument of a module's own command line (``python -m game.content.songs [FOLDER]``):
    the folder to write into, checked like every output folder."""
    parser = Parser(prog=prog)
    parser.add_argument("folder", nargs="?", type=output_dir, default=default, help=f"default: {default}")
    return parser.parse_args(sys.argv[1:] if argv is None else argv).folder


def say(message: str) -> None:
    """One line for the user on stderr (used by commands for an argument found bad after parsing)."""
    print(" ".join(message.split()), file=sys.stderr)


def songs_args(p: argparse.ArgumentParser) -> None:
    """``--songs-dir`` (repeatable)."""
    p.add_argument("--songs-dir", action="append", type=path_arg, default=[],
                   help="a StepMania Songs/ folder (repeatable); the bundled songs are always included")


def stages_args(p: argparse.ArgumentParser) -> None:
    """``--stages-dir`` (repeatable)."""
    p.add_argument("--stages-dir", action="append", type=path_arg, default=[],
                   help="a folder of stage .toml files (repeatable); the bundled stages are always included")


def stage_choice_args(p: argparse.ArgumentParser) -> None:
    """``--stages-dir`` and one of ``--stage NAME`` / ``--no-stage``."""
    stages_args(p)
    which = p.add_mutually_exclusive_group()
    which.add_argument("--stage", default=None,
                       help="the stage behind the track (default: the song's own, else the default_stage setting)")
    which.add_argument("--no-stage", action="store_true", help="no 3D stage: the plain background (fastest)")
