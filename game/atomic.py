"""Atomic file writes: a reader sees the old file or the new one, never half of either.

The data goes to a temporary file in the target's own directory (so the final
rename never crosses a file system), is flushed and fsynced, then moved over
the target with ``os.replace``, which is atomic on POSIX and Windows. A process
killed mid-write leaves its temporary file behind; the next successful write of
the same target removes such leftovers once they are an hour old.
"""

from __future__ import annotations

import contextlib
import errno
import glob
import os
import stat
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO

__all__ = ["atomic_open", "write_bytes_atomic", "write_png_atomic", "write_text_atomic"]

STALE_TEMP_S = 3600.0  # a temporary file this old belongs to no write in progress


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "w", encoding: str = "utf-8") -> Iterator[IO]:
    """Open a temporary file to write; on a clean exit it replaces ``path``, on an error it is removed."""
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open mode must be 'w' or 'wb', not {mode!r}")
    target = Path(path)
    _refuse_special(target)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        # newline="" keeps "\n" as written, so files are byte-identical on every platform.
        text_args = {"encoding": encoding, "newline": ""} if mode == "w" else {}
        with os.fdopen(fd, mode, **text_args) as f:
            yield f
            f.flush()
            if hasattr(os, "fchmod"):  # POSIX only
                os.fchmod(f.fileno(), _default_mode())
            os.fsync(f.fileno())
        os.replace(tmp_name, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        raise
    _fsync_dir(target.parent)
    _remove_stale_temps(target)


def _refuse_special(target: Path) -> None:
    """The rename would replace whatever stands at ``target``: a device (``/dev/null``, as root), a FIFO or a
    folder is refused (NotRegularFileError) instead; a symlink is replaced as a link, as before."""
    try:
        mode = target.lstat().st_mode
    except OSError:  # nothing there (or nothing we can see): the write itself says what is wrong
        return
    if not (stat.S_ISREG(mode) or stat.S_ISLNK(mode)):
        from game.userfile import NotRegularFileError

        raise NotRegularFileError(errno.EEXIST, "is not a regular file; not replacing it", str(target))


def write_text_atomic(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_open(path, "w", encoding) as f:
        f.write(text)


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_open(path, "wb") as f:
        f.write(data)


def _remove_stale_temps(target: Path) -> None:
    """Delete the temporary files of interrupted writes of ``target`` (named as ``atomic_open`` names them)."""
    now = time.time()
    for leftover in target.parent.glob(f".{glob.escape(target.name)}.*.tmp"):
        with contextlib.suppress(OSError):
            if now - leftover.stat().st_mtime > STALE_TEMP_S:
                leftover.unlink()


def write_png_atomic(path: str | os.PathLike[str], rgb: object) -> None:
    """Write an (h, w, 3) uint8 image (top row first) as a PNG to ``path`` atomically, making its folder."""
    import io

    from PIL import Image

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    Image.fromarray(rgb, "RGB").save(buffer, format="PNG")
    write_bytes_atomic(path, buffer.getvalue())


def _default_mode() -> int:
    """The mode a plain ``open`` would give a new file (0666 less the umask); mkstemp makes files 0600."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _fsync_dir(directory: Path) -> None:
    """Persist the rename itself (POSIX); directories cannot be opened this way on Windows."""
    if os.name != "posix":
        return
    dir_fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)
