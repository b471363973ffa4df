"""The walk over the songs folders and the stamps that tell whether a cached song still holds (its folder's mtime,
and the size and mtime of the files its record depends on). Paths are str here: ``pathlib`` costs ~5 us an
operation, the walk of 10,000 songs does several each."""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from game.chart.loader import SIMFILE_SUFFIXES

__all__ = ["Found", "files_stamp", "is_simfile_name", "listing", "mtime_of", "names_of", "relisted", "still_holds",
           "walk"]


@dataclass(frozen=True)
class Found:
    """A song folder found by the walk (its path as a str): its pack, the folder's mtime, and its file names when
    it was listed."""

    path: str
    root: Path
    pack: str
    mtime: int
    names: tuple[str, ...] | None  # None: known to the cache and unchanged, so not listed

    @property
    def key(self) -> bytes:
        return os.fsencode(self.path)


def walk(roots: Iterable[Path], known: dict[bytes, int]) -> Iterator[Found]:
    """Every song folder under ``roots`` once (the first way it is reached): ``root`` itself, its children and
    grandchildren that hold a simfile; a song folder's own subfolders are not searched. A folder the cache knows
    whose mtime is unchanged is a song folder still, so it is not listed."""
    seen: set[str] = set()
    for root in roots:
        root = Path(root)
        top = listing(os.fspath(root))
        if top is None:
            continue
        try:
            base = os.fspath(root.resolve())
        except (OSError, RuntimeError):
            continue
        start = len(os.fspath(root))
        for found, linked in _song_folders(root, top, known):
            where = os.path.realpath(found.path) if linked else base + found.path[start:]
            if where not in seen:
                seen.add(where)
                yield found


def _song_folders(root: Path, top: list[os.DirEntry], known: dict[bytes, int]) -> Iterator[tuple[Found, bool]]:
    """The song folders of one songs folder (its packs as ``pack_of`` names them), each with whether a link led
    there."""
    if _has_simfile(top):
        path = os.fspath(root)
        yield Found(path, root, "", mtime_of(path), names_of(top)), False
        return
    for child in _dirs(top):
        found = _song_at(root, child, "", known)
        if found is not None:
            yield found, child.is_symlink()
            continue
        for song in _dirs(listing(child.path) or []):
            found = _song_at(root, song, child.name, known)
            if found is not None:
                yield found, child.is_symlink() or song.is_symlink()


def _song_at(root: Path, entry: os.DirEntry, pack: str, known: dict[bytes, int]) -> Found | None:
    """The song folder at ``entry``, or None (no simfile in it, or unreadable)."""
    try:
        mtime = entry.stat().st_mtime_ns
    except OSError:
        return None
    if known.get(os.fsencode(entry.path)) == mtime:
        return Found(entry.path, root, pack, mtime, None)
    entries = listing(entry.path)
    if entries is None or not _has_simfile(entries):
        return None
    return Found(entry.path, root, pack, mtime, names_of(entries))


def relisted(item: Found) -> Found:
    """A known folder whose stamp no longer holds, listed now to be read."""
    return Found(item.path, item.root, item.pack, item.mtime, names_of(listing(item.path) or []))


def listing(folder: str) -> list[os.DirEntry] | None:
    """The folder's entries by name; None when it cannot be listed."""
    try:
        with os.scandir(folder) as entries:
            return sorted(entries, key=lambda e: e.name)
    except OSError:
        return None


def _dirs(entries: list[os.DirEntry]) -> list[os.DirEntry]:
    """Visible subfolders."""
    out = []
    for e in entries:
        try:
            if not e.name.startswith(".") and e.is_dir():
                out.append(e)
        except OSError:
            continue
    return out


def _has_simfile(entries: list[os.DirEntry]) -> bool:
    """Whether a listing directly holds a .ssc or .sm file (hidden files do not count)."""
    for e in entries:
        try:
            if is_simfile_name(e.name) and e.is_file():
                return True
        except OSError:
            continue
    return False


def is_simfile_name(name: str) -> bool:
    return not name.startswith(".") and os.path.splitext(name)[1].lower() in SIMFILE_SUFFIXES


def names_of(entries: list[os.DirEntry]) -> tuple[str, ...]:
    return tuple(e.name for e in entries)


def mtime_of(path: str) -> int:
    try:
        return os.stat(path).st_mtime_ns
    except OSError:
        return -1


def files_stamp(path: str, names: Iterable[str]) -> list:
    """``[[name, size, mtime], ...]`` of files in folder ``path`` (-1s for one that is not there)."""
    files = []
    for name in names:
        try:
            st = os.stat(os.path.join(path, name))
            files.append([name, st.st_size, st.st_mtime_ns])
        except OSError:
            files.append([name, -1, -1])
    return files


def still_holds(item: Found, mtime: int, data: str) -> dict | None:
    """The cached record of ``item`` when its row's stamp still holds (folder mtime, then each file's size and
    mtime), else None (so the song is read again)."""
    if mtime != item.mtime:
        return None
    try:
        files, record = json.loads(data)
        if not isinstance(record, dict) or files_stamp(item.path, [name for name, _, _ in files]) != files:
            return None
    except (TypeError, ValueError):
        return None
    return record
