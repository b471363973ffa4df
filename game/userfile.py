"""Reading a file the user owns (settings, scores, replays, stages): regular files only, never a hang.

A FIFO, a device or a folder standing where a settings or scores file should be would block ``open`` (a FIFO
waits for a writer) or feed endless data (``/dev/zero``). :func:`read_user_bytes` opens without blocking,
checks what it opened and refuses anything that is not a regular file with :class:`NotRegularFileError` (an
``OSError``, so callers that already handle unreadable files handle this too). A size limit refuses files too
large to be what they claim.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

__all__ = ["NotRegularFileError", "FileTooLargeError", "read_user_bytes", "read_user_text"]

_NONBLOCK = getattr(os, "O_NONBLOCK", 0)  # POSIX: a FIFO opens at once instead of waiting for a writer


class NotRegularFileError(OSError):
    """The path is a FIFO, a device, a socket or a folder: it is not read."""


class FileTooLargeError(OSError):
    """The file is larger than its reader's limit: it is not read."""


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "something else"


def read_user_bytes(path: str | os.PathLike[str], max_bytes: int | None = None) -> bytes:
    """The bytes of the regular file ``path``; raises FileNotFoundError, NotRegularFileError, FileTooLargeError
    or another OSError. Never blocks on a FIFO and never reads past ``max_bytes`` (+1)."""
    name = os.fspath(path)
    try:
        fd = os.open(name, os.O_RDONLY | _NONBLOCK | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0))
    except IsADirectoryError:
        raise NotRegularFileError(errno.EISDIR, "is a folder, not a file", name) from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise NotRegularFileError(errno.EINVAL, f"is {_kind(mode)}, not a regular file", name)
        if _NONBLOCK:
            os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=True) as f:
            fd = -1
            data = f.read() if max_bytes is None else f.read(max_bytes + 1)
    finally:
        if fd >= 0:
            os.close(fd)
    if max_bytes is not None and len(data) > max_bytes:
        raise FileTooLargeError(errno.EFBIG, f"is larger than {max_bytes} bytes", name)
    return data


def read_user_text(path: str | os.PathLike[str], max_bytes: int | None = None, encoding: str = "utf-8") -> str:
    """:func:`read_user_bytes` decoded (UnicodeDecodeError when it is not ``encoding``)."""
    return read_user_bytes(Path(path), max_bytes).decode(encoding)
