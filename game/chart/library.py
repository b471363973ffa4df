"""The song library: scan StepMania song folders into playable songs and broken ones (with reasons), through the
song cache (``game.chart.song_cache``).

A song folder is ``<dir>/<pack>/<song>/``, ``<dir>/<song>/`` or ``<dir>`` itself, holding a .ssc or .sm file. One
the cache knows whose stamp still holds (the folder's own mtime, which changes when a file in it is added, removed
or renamed, and the size and mtime of its simfiles and audio file) is listed from its cached record without being
opened; the others are read in full (``load_song``: the notes are counted and hashed for the wheel and the score
book), in worker processes when there are many, and their records written to the cache in one transaction every
quarter second. A listed chart reads its notes from the simfile when first played (``Chart.load``). Rows of
folders no longer found under a scanned songs folder are dropped. The walk and the stamps are in
``game.chart.song_walk``, the records in ``game.chart.song_records``, the worker processes in
``game.chart.scan_worker``.
"""

from __future__ import annotations

import contextlib
import gc
import json
import os
import threading
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from game.chart.loader import load_song
from game.chart.scan_worker import idle_cores, read_in_workers
from game.chart.song import BrokenSong, Song
from game.chart.song_cache import SongCache
from game.chart.song_records import read_folder, song_from_record
from game.chart.song_walk import Found, listing, mtime_of, names_of, relisted, still_holds, walk
from game.messages import cut
from game.names import printable

__all__ = ["LOADER_VERSION", "LibraryScan", "ScanProgress", "find_song", "library_key", "pack_of", "read_song",
           "same_name", "scan_songs"]

# Raise it when the loader reads songs differently: every cached song is read again. 2: the background, the
# folder's banner and background images and StepMania's preview start are kept.
LOADER_VERSION = "2"
PARALLEL_FROM = 96  # songs to read at which worker processes pay for their start (~0.5 s each)
BATCH_S = 0.25  # songs are handed over, and written to the cache, this often
SongKey = tuple[str, str, str]


@dataclass(frozen=True)
class ScanProgress:
    """Where a scan stands: song folders found, songs listed (from the cache or read), and of those to read."""

    found: int = 0
    listed: int = 0
    cached: int = 0
    to_read: int = 0
    read: int = 0
    walking: bool = True
    finished: bool = False


class LibraryScan:
    """One scan of the songs folders ``roots``, run at once (``run``) or in a background thread (``start``);
    its songs are handed over in batches, each ``(library_key, song)`` (``take``). ``cache_path`` None: no cache.
    ``workers``: processes reading songs (None: as many as there are idle cores, from ``PARALLEL_FROM`` songs on; 0:
    read in this process)."""

    def __init__(self, roots: Iterable[Path], cache_path: Path | None = None, workers: int | None = None,
                 version: str = LOADER_VERSION) -> None:
        self.roots = [Path(root) for root in roots]
        self.cache_path = cache_path
        self.workers = workers
        self.version = version
        self.warnings: list[str] = []  # one line per problem with the cache (the songs' own are their reasons)
        self._lock = threading.Lock()
        self._songs: list[tuple[SongKey, Song]] = []
        self._broken: list[BrokenSong] = []
        self._progress = ScanProgress()
        self._thread: threading.Thread | None = None
        self._done = threading.Event()
        self._stop = threading.Event()

    # -- the caller's side --------------------------------------------------------------------------------------

    def start(self) -> LibraryScan:
        """Scan in a background thread (a daemon: a game that quits does not wait for it)."""
        self._thread = threading.Thread(target=self.run, name="song-scan", daemon=True)
        self._thread.start()
        return self

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the scan is over (True) or ``timeout`` passes (False)."""
        return self._done.wait(timeout)

    def stop(self, timeout: float = 5.0) -> bool:
        """Ask the scan to end after the song it is reading (what was read is in the cache) and wait for it."""
        self._stop.set()
        return self.wait(timeout) if self._thread is not None else True

    @property
    def progress(self) -> ScanProgress:
        with self._lock:
            return self._progress

    def take(self) -> tuple[list[tuple[SongKey, Song]], list[BrokenSong]]:
        """The songs and broken songs found since the last call."""
        with self._lock:
            songs, broken = self._songs, self._broken
            self._songs, self._broken = [], []
        return songs, broken

    def results(self) -> tuple[list[Song], list[BrokenSong]]:
        """Everything not taken yet, sorted as the library is: songs by pack, title and folder; broken by folder."""
        songs, broken = self.take()
        songs.sort(key=lambda item: item[0])
        broken.sort(key=lambda b: str(b.folder).casefold())
        return [song for _, song in songs], broken

    # -- the scan -----------------------------------------------------------------------------------------------

    def run(self) -> None:
        """Scan now, in this thread."""
        try:
            self._scan()
        finally:
            with self._lock:
                self._progress = _replace(self._progress, walking=False, finished=True)
            self._done.set()

    def _scan(self) -> None:
        cache = SongCache.open(self.cache_path, self.version, self.warnings) if self.cache_path else None
        try:
            with _gc_paused():  # tens of thousands of objects that all live on: collections would only rescan them
                rows = _cached_rows(cache, self.warnings)
                found = list(walk(self.roots, {key: mtime for key, (_, mtime, _) in rows.items()}))
                with self._lock:
                    self._progress = _replace(self._progress, found=len(found))
                hits, misses = [], []
                for item in found:
                    row = rows.get(item.key)
                    record = still_holds(item, row[1], row[2]) if row is not None else None
                    if record is not None:
                        hits.append((item, record))
                    else:
                        misses.append(item if item.names is not None else relisted(item))
                self._hand_over(hits, cached=True)
            with self._lock:
                self._progress = _replace(self._progress, walking=False, to_read=len(misses))
            self._read(misses, cache)
            if cache is not None:
                self._prune(cache, rows, found)
        finally:
            if cache is not None:
                cache.close()

    def _read(self, misses: list[Found], cache: SongCache | None) -> None:
        """Read the songs the cache cannot list, in batches, writing each batch to the cache."""
        pending: list[tuple[Found, tuple[list, dict]]] = []
        last = time.monotonic()

        def flush() -> None:
            if pending:
                self._store(pending, cache)
                self._hand_over([(item, record) for item, (_, record) in pending], cached=False)
                pending.clear()

        batches = self._read_all(misses)
        try:
            for batch in batches:
                pending.extend(batch)
                if time.monotonic() - last >= BATCH_S:
                    flush()
                    last = time.monotonic()
                if self._stop.is_set():
                    break
        finally:
            batches.close()  # worker processes told to end
            flush()

    def _read_all(self, misses: list[Found]) -> Iterator[list[tuple[Found, tuple[list, dict]]]]:
        """Each read song with its (stamp, record), a few at a time, in worker processes when there are many."""
        workers = self.workers if self.workers is not None else idle_cores()
        if workers < 2 or len(misses) < (PARALLEL_FROM if self.workers is None else 2):
            for item in misses:
                yield [(item, read_folder(item.path, item.names or (), load_song))]
            return
        yield from read_in_workers(misses, workers)

    def _store(self, pending: Sequence[tuple[Found, tuple[list, dict]]], cache: SongCache | None) -> None:
        if cache is None:
            return
        try:
            cache.put([(item.key, _key(item.root), item.mtime, json.dumps([files, record]))
                       for item, (files, record) in pending])
        except Exception as exc:  # noqa: BLE001 - a full disk or a locked file must not stop the scan
            self.warnings.append(f"{cache.path}: cannot write the song cache ({cut(str(exc), 120)})")

    def _prune(self, cache: SongCache, rows: dict[bytes, tuple[bytes, Any, Any]], found: list[Found]) -> None:
        """Drop the rows of folders no longer found under the songs folders scanned now."""
        roots = {_key(root) for root in self.roots}
        seen = {item.key for item in found}
        gone = [key for key, (root, _, _) in rows.items() if root in roots and key not in seen]
        if gone:
            try:
                cache.delete(gone)
            except Exception as exc:  # noqa: BLE001
                self.warnings.append(f"{cache.path}: cannot write the song cache ({cut(str(exc), 120)})")

    def _hand_over(self, items: list[tuple[Found, dict]], cached: bool) -> None:
        songs, broken = [], []
        for item, record in items:
            song = song_from_record(Path(item.path), record)
            if isinstance(song, BrokenSong):
                broken.append(song)
            else:
                songs.append((library_key(song, item.pack), song))
        with self._lock:
            self._songs.extend(songs)
            self._broken.extend(broken)
            p = self._progress
            self._progress = _replace(p, listed=p.listed + len(items), cached=p.cached + len(items) * cached,
                                      read=p.read + len(items) * (not cached))


def scan_songs(dirs: Iterable[Path], cache_path: Path | None = None, workers: int | None = None,
               warnings: list[str] | None = None) -> tuple[list[Song], list[BrokenSong]]:
    """Load every song under ``dirs`` (``<dir>/<pack>/<song>/``, ``<dir>/<song>/`` or ``<dir>``), through the
    cache at ``cache_path`` when one is given (its problems, one line each, go to ``warnings``).

    Songs are sorted by pack, then title; broken ones (including songs whose audio file is
    missing, which cannot be played) come back with a one-line reason. Folders without a
    simfile are skipped silently, missing ``dirs`` too. Never raises for a bad song.
    """
    scan = LibraryScan(dirs, cache_path, workers)
    scan.run()
    if warnings is not None:
        warnings.extend(scan.warnings)
    return scan.results()


def read_song(folder: Path, roots: Sequence[Path], cache_path: Path | None, warnings: list[str]) -> Song | BrokenSong:
    """Read one song folder now (a song written while the game runs, or one that changed since it was listed),
    its cache row written, under the songs folder of ``roots`` it is in; cache problems go to ``warnings``."""
    folder = Path(folder)
    root = next((Path(r) for r in roots if _pack_under(Path(r), folder) is not None), folder)
    item = Found(os.fspath(folder), root, pack_of(folder, roots), mtime_of(os.fspath(folder)),
                 names_of(listing(os.fspath(folder)) or []))
    files, record = read_folder(item.path, item.names or (), load_song)
    cache = SongCache.open(cache_path, LOADER_VERSION, warnings) if cache_path is not None else None
    if cache is not None:
        try:
            cache.put([(item.key, _key(item.root), item.mtime, json.dumps([files, record]))])
        except Exception as exc:  # noqa: BLE001
            warnings.append(f"{cache.path}: cannot write the song cache ({cut(str(exc), 120)})")
        finally:
            cache.close()
    return song_from_record(folder, record)


def _cached_rows(cache: SongCache | None, warnings: list[str]) -> dict[bytes, tuple[bytes, int, str]]:
    """The cache's rows (their data is read only for the folders found); none when it cannot be read."""
    if cache is None:
        return {}
    try:
        return cache.rows()
    except Exception as exc:  # noqa: BLE001 - sqlite reading a page damaged since the check
        warnings.append(f"{cache.path}: cannot read the song cache ({cut(str(exc), 120)}); reading every song")
        return {}


def _key(path: Path) -> bytes:
    """A path as the cache keys it: its real bytes."""
    return os.fsencode(path)


@contextlib.contextmanager
def _gc_paused() -> Iterator[None]:
    """The cyclic garbage collector off while the list is built (reference counting still frees what is dropped),
    then what lives on frozen (``gc.freeze``: the song list lives as long as the game, and a collection that
    walked its hundreds of thousands of objects would take ~0.4 s, at once or in the middle of a play)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        if enabled:
            gc.enable()


def _replace(progress: ScanProgress, **changes: Any) -> ScanProgress:
    return ScanProgress(**{**vars(progress), **changes})


# -- packs, keys and finding a song -----------------------------------------------------------------------------


def _pack_under(root: Path, folder: Path) -> str | None:
    """The pack of a song folder found under ``root``: none for ``root`` itself or ``<root>/<song>``, ``<pack>``
    for ``<root>/<pack>/<song>``; None when ``folder`` is not where a scan of ``root`` looks."""
    try:
        parts = folder.relative_to(root).parts
    except ValueError:
        return None
    return "" if len(parts) <= 1 else parts[0] if len(parts) == 2 else None


def pack_of(folder: Path, roots: Iterable[Path]) -> str:
    """The pack ``scan_songs(roots)`` gives a song folder (the same rule, ``_pack_under``): the paths as they
    are first, then resolved (a folder named through links); the folder above for a song outside every root."""
    roots = [Path(root) for root in roots]
    for resolve in (False, True):
        for root in roots:
            pack = _pack_under(root.resolve() if resolve else root, folder.resolve() if resolve else folder)
            if pack is not None:
                return pack
    return folder.parent.name


def library_key(song: Song, pack: str) -> SongKey:
    """Where a song sorts in the library: pack (its folder's parent under a songs folder), title, folder name."""
    return pack.casefold(), song.title.casefold(), song.folder.name.casefold()


def find_song(songs: Sequence[Song], name: str) -> Song | None:
    """The song whose title or folder name (as stored or as shown) is ``name`` (case-insensitive), else the
    first whose title or folder name contains it, else None. ``pack/song`` (the pack: the folder holding the
    song's folder, as the ``songs`` command lists it) looks in that pack only, for a song that a name alone
    finds in several packs (a song autochart made beside a bundled one of the same name); a name whose part
    before the last ``/`` is no pack is matched whole."""
    wanted = name.strip().casefold()
    if not wanted:
        return None
    pack, _, rest = wanted.replace("\\", "/").rpartition("/")
    if pack and rest:
        in_pack = [song for song in songs if song.folder.parent.name.casefold() == pack
                   or printable(song.folder.parent.name).casefold() == pack]
        found = _match(in_pack, rest)
        if found is not None:
            return found
    return _match(songs, wanted)


def same_name(songs: Sequence[Song], song: Song) -> list[Song]:
    """The songs whose folder name is ``song``'s (case-insensitive), ``song`` first: more than one when packs
    hold a song of the same name."""
    name = song.name.casefold()
    return [song, *(other for other in songs if other is not song and other.name.casefold() == name)]


def _match(songs: Sequence[Song], wanted: str) -> Song | None:
    names = [(song, (song.title.casefold(), song.name.casefold(), song.display_name.casefold())) for song in songs]
    for song, known in names:
        if wanted in known:
            return song
    for song, known in names:
        if any(wanted in text for text in known):
            return song
    return None
