"""Atomic file writes: a reader sees the old file or the new one, never half of either.

The data goes to a temporary file in the target's own directory (so the final
rename never crosses a file system), is flushed and fsynced, then moved over
the target with ``os.replace``, which is atomic on POSIX and Windows. A process
killed mid-write leaves its temporary file behind. The temporary name carries the
writer's pid, so a leftover is known at once: its process is gone (or is a later
process that took the pid). :func:`clean_stale_temps` removes them when a program
opens its folder, and each write removes those of its own target; a write in
progress (of this process or a live one) is never touched.
"""

from __future__ import annotations

import contextlib
import errno
import glob
import os
import re
import stat
import tempfile
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO

__all__ = ["atomic_open", "clean_stale_temps", "write_bytes_atomic", "write_png_atomic", "write_text_atomic"]

STALE_TEMP_S = 3600.0  # a temporary file this old belongs to no write in progress, whatever its name says
# ``.<target>.<pid>-<mkstemp's 8 characters>.tmp``; names of older versions have no pid
_TEMP_NAME = re.compile(r"^\.(?P<target>.+)\.(?:(?P<pid>\d{1,7})-)?[a-z0-9_]{8}\.tmp$")
_PID_MAX = 1 << 22  # Linux's PID_MAX_LIMIT: a bigger number is not a pid


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "w", encoding: str = "utf-8") -> Iterator[IO]:
    """Open a temporary file to write; on a clean exit it replaces ``path``, on an error it is removed."""
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open mode must be 'w' or 'wb', not {mode!r}")
    target = Path(path)
    _refuse_special(target)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.{os.getpid()}-", suffix=".tmp", dir=target.parent)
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


def clean_stale_temps(folder: str | os.PathLike[str]) -> int:
    """Remove the temporary files that interrupted writes left in ``folder``; how many were removed.

    Call it when a program opens a folder it saves into (scores, replays, settings). A missing or unreadable
    folder has none.
    """
    try:
        candidates = list(Path(folder).glob(".*.tmp"))
    except OSError:
        return 0
    return _remove_stale(candidates)


def _remove_stale_temps(target: Path) -> None:
    """Delete the temporary files of interrupted writes of ``target`` (named as ``atomic_open`` names them)."""
    _remove_stale(target.parent.glob(f".{glob.escape(target.name)}.*.tmp"))


def _remove_stale(candidates: Iterable[Path]) -> int:
    removed = 0
    now = time.time()
    for path in candidates:
        match = _TEMP_NAME.match(path.name)
        if match is None:
            continue  # not a name atomic_open gives: not ours to delete
        with contextlib.suppress(OSError):
            if _is_stale(match.group("pid"), path.stat().st_mtime, now):
                path.unlink()
                removed += 1
    return removed


def _is_stale(pid_text: str | None, mtime: float, now: float) -> bool:
    """Whether a temporary file written at ``mtime`` by process ``pid_text`` belongs to no write in progress."""
    if now - mtime > STALE_TEMP_S:
        return True
    pid = int(pid_text) if pid_text else 0
    if not 0 < pid < _PID_MAX or os.name != "posix":
        return False  # an older name, or no way to ask (os.kill(pid, 0) is not a probe on Windows): wait
    if pid != os.getpid() and not _alive(pid):
        return True
    started = _start_time(pid)
    # written before that process began (the boot time is whole seconds): the pid was reused, the writer is gone
    return started is not None and mtime < started - 2.0


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists (POSIX)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # PermissionError: it exists, owned by another user
        return True
    return True


def _start_time(pid: int) -> float | None:
    """When process ``pid`` started (Unix time, Linux's /proc), or None when this cannot be told."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        boot = next(line for line in Path("/proc/stat").read_text().splitlines() if line.startswith("btime "))
        ticks = int(stat[stat.rindex(")") + 2:].split()[19])  # field 22, starttime, in clock ticks since boot
        return int(boot.split()[1]) + ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, StopIteration):
        return None


def write_png_atomic(path: str | os.PathLike[str], rgb: object, image_format: str = "PNG") -> None:
    """Write an (h, w, 3) uint8 image (top row first) as a PNG (or ``image_format``, e.g. JPEG at quality 80) to
    ``path`` atomically, making its folder."""
    import io

    from PIL import Image

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    options = {"quality": 80} if image_format == "JPEG" else {}
    Image.fromarray(rgb, "RGB").save(buffer, format=image_format, **options)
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
