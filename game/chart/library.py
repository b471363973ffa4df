"""The song library: scan StepMania song folders into playable songs and broken ones (with reasons), through the
song cache (``game.chart.song_cache``).

A song folder is ``<dir>/<pack>/<song>/``, ``<dir>/<song>/`` or ``<dir>`` itself, holding a .ssc or .sm file. One
the cache knows whose stamp still holds (the folder's own mtime, which changes when a file in it is added, removed
or renamed, and the size and mtime of its simfiles and audio file) is listed from its cached record without being
opened; the others are read in full (``load_song``: the notes are counted and hashed for the wheel and the score
book), in worker processes when there are many, and their records written to the cache in one transaction every
quarter second. A listed chart reads its notes from the simfile when first played (``Chart.load``). Rows of
folders no longer found under a scanned songs folder are dropped.
"""

from __future__ import annotations

import functools
import json
import os
import threading
import time
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import astuple, dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from game.chart.loader import SIMFILE_SUFFIXES, SongLoadError, load_song, music_warning
from game.chart.notes import NoteCounts
from game.chart.song import BrokenSong, Chart, Song
from game.chart.song_cache import SongCache
from game.messages import cut

__all__ = ["LOADER_VERSION", "LibraryScan", "ScanProgress", "find_song", "library_key", "pack_of", "scan_songs"]

LOADER_VERSION = "1"  # raise it when the loader reads songs differently: every cached song is read again
PARALLEL_FROM = 96  # songs to read at which worker processes pay for their start (~0.5 s each)
CHUNK = 24  # songs a worker reads per task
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


@dataclass(frozen=True)
class _Found:
    """A song folder found by the walk: its pack, the folder's mtime, and its file names when it was listed."""

    folder: Path
    root: Path
    pack: str
    mtime: int
    names: tuple[str, ...] | None  # None: known to the cache and unchanged, so not listed


class LibraryScan:
    """One scan of the songs folders ``roots``, run at once (``run``) or in a background thread (``start``);
    its songs are handed over in batches, each ``(library_key, song)`` (``take``). ``cache_path`` None: no cache.
    ``workers``: processes reading songs (None: as many as there are cores, from ``PARALLEL_FROM`` songs on; 0:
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

    # -- the caller's side --------------------------------------------------------------------------------------

    def start(self) -> LibraryScan:
        """Scan in a background thread (a daemon: a game that quits does not wait for it)."""
        self._thread = threading.Thread(target=self.run, name="song-scan", daemon=True)
        self._thread.start()
        return self

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the scan is over (True) or ``timeout`` passes (False)."""
        return self._done.wait(timeout)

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
            rows = _cached_rows(cache, self.warnings)
            found = list(_walk(self.roots, {key: stamp[0] for key, (_, stamp, _) in rows.items()}))
            with self._lock:
                self._progress = _replace(self._progress, found=len(found))
            hits, misses = [], []
            for item in found:
                row = rows.get(_key(item.folder))
                if row is not None and _stamp(item.folder, item.mtime, row[1]) == row[1]:
                    hits.append((item, row[2]))
                else:
                    misses.append(item if item.names is not None else _relisted(item))
            self._hand_over([(item, record) for item, record in hits], cached=True)
            with self._lock:
                self._progress = _replace(self._progress, walking=False, to_read=len(misses))
            self._read(misses, cache)
            if cache is not None:
                self._prune(cache, rows, found)
        finally:
            if cache is not None:
                cache.close()

    def _read(self, misses: list[_Found], cache: SongCache | None) -> None:
        """Read the songs the cache cannot list, in batches, writing each batch to the cache."""
        pending: list[tuple[_Found, tuple[list, dict]]] = []
        last = time.monotonic()

        def flush() -> None:
            if pending:
                self._store(pending, cache)
                self._hand_over([(item, record) for item, (_, record) in pending], cached=False)
                pending.clear()

        for batch in self._read_all(misses):
            pending.extend(batch)
            if time.monotonic() - last >= BATCH_S:
                flush()
                last = time.monotonic()
        flush()

    def _read_all(self, misses: list[_Found]) -> Iterator[list[tuple[_Found, tuple[list, dict]]]]:
        """Each read song with its (stamp, record), a few at a time, in worker processes when there are many."""
        workers = self.workers if self.workers is not None else (os.cpu_count() or 1)
        if workers < 2 or len(misses) < (PARALLEL_FROM if self.workers is None else 2):
            for item in misses:
                yield [(item, read_folder(item.folder, item.mtime, item.names or ()))]
            return
        chunks = [misses[i:i + CHUNK] for i in range(0, len(misses), CHUNK)]
        with ProcessPoolExecutor(max_workers=min(workers, len(chunks)), mp_context=get_context("spawn")) as pool:
            futures: dict[Future, list[_Found]] = {
                pool.submit(read_folders, [(str(i.folder), i.mtime, i.names or ()) for i in chunk]): chunk
                for chunk in chunks}
            while futures:
                done, _ = wait(futures, return_when=FIRST_COMPLETED)
                for future in done:
                    chunk = futures.pop(future)
                    try:
                        read = future.result()
                    except Exception:  # noqa: BLE001 - a worker that died (killed, out of memory): read them here
                        read = [read_folder(i.folder, i.mtime, i.names or ()) for i in chunk]
                    yield list(zip(chunk, read, strict=True))

    def _store(self, pending: Sequence[tuple[_Found, tuple[list, dict]]], cache: SongCache | None) -> None:
        if cache is None:
            return
        try:
            cache.put([(_key(item.folder), _key(item.root), json.dumps(stamp), json.dumps(record))
                       for item, (stamp, record) in pending])
        except Exception as exc:  # noqa: BLE001 - a full disk or a locked file must not stop the scan
            self.warnings.append(f"{cache.path}: cannot write the song cache ({cut(str(exc), 120)})")

    def _prune(self, cache: SongCache, rows: dict[bytes, tuple[bytes, Any, Any]], found: list[_Found]) -> None:
        """Drop the rows of folders no longer found under the songs folders scanned now."""
        roots = {_key(root) for root in self.roots}
        seen = {_key(item.folder) for item in found}
        gone = [key for key, (root, _, _) in rows.items() if root in roots and key not in seen]
        if gone:
            try:
                cache.delete(gone)
            except Exception as exc:  # noqa: BLE001
                self.warnings.append(f"{cache.path}: cannot write the song cache ({cut(str(exc), 120)})")

    def _hand_over(self, items: list[tuple[_Found, dict]], cached: bool) -> None:
        songs, broken = [], []
        for item, record in items:
            song = song_from_record(item.folder, record)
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


# -- reading one folder (in a worker process or here) ---------------------------------------------------------


def read_folders(jobs: list[tuple[str, int, tuple[str, ...]]]) -> list[tuple[list, dict]]:
    """``read_folder`` for each ``(folder, mtime, names)``: what a worker process runs."""
    return [read_folder(Path(folder), mtime, names) for folder, mtime, names in jobs]


def read_folder(folder: Path, mtime: int, names: Iterable[str]) -> tuple[list, dict]:
    """The stamp (taken before the simfile is read) and record of one song folder; never raises."""
    simfiles = sorted(name for name in names if _is_simfile_name(name))
    stamp = _stamp_of(folder, mtime, simfiles)
    try:
        song = load_song(folder)
    except SongLoadError as exc:
        return stamp, {"broken": str(exc)}
    except Exception as exc:  # noqa: BLE001 - a bug or an OS oddity must not take the whole library down
        return stamp, {"broken": f"{folder}: unexpected error: {cut(f'{type(exc).__name__}: {exc}')}"}
    if song.music_path is None:
        return stamp, {"broken": f"{song.simfile_path}: {music_warning(song)}"}
    music = _relative(folder, song.music_path)
    stamp[1] += _stamp_of(folder, mtime, [music] if music is not None else [])[1]
    return stamp, song_record(song)


def song_record(song: Song) -> dict:
    """What the cache keeps of a song: the wheel's fields and each chart's counts and digest (JSON types)."""
    folder = song.folder
    return {"title": song.title, "artist": song.artist, "simfile": _relative(folder, song.simfile_path),
            "music": _relative(folder, song.music_path), "banner": _relative(folder, song.banner),
            "bpm": list(song.bpm_range), "length": song.length_s, "sample": [song.sample_start, song.sample_length],
            "stage": song.stage, "warnings": list(song.warnings),
            "charts": [[c.difficulty, c.meter, c.description, list(c.unsupported), list(astuple(c.counts)),
                        c.digest] for c in song.charts]}


def song_from_record(folder: Path, record: dict) -> Song | BrokenSong:
    """The song a record lists, its charts read from the simfile when first played; a record that does not
    hold together is a BrokenSong saying so."""
    if "broken" in record:
        return BrokenSong(folder, str(record["broken"]))
    try:
        simfile = folder / record["simfile"]
        listed = _ListedSong(folder, simfile)
        charts = tuple(Chart(str(difficulty), int(meter), str(description), unsupported=tuple(map(str, unsupported)),
                             counts=NoteCounts(*map(int, counts)), digest=str(digest),
                             source=functools.partial(listed.chart, i, str(digest)))
                       for i, (difficulty, meter, description, unsupported, counts, digest)
                       in enumerate(record["charts"]))
        return Song(title=str(record["title"]), artist=str(record["artist"]), folder=folder, simfile_path=simfile,
                    music_path=None if record["music"] is None else folder / record["music"],
                    bpm_range=(float(record["bpm"][0]), float(record["bpm"][1])), length_s=float(record["length"]),
                    sample_start=float(record["sample"][0]), sample_length=float(record["sample"][1]),
                    stage=None if record["stage"] is None else str(record["stage"]), charts=charts,
                    warnings=tuple(map(str, record["warnings"])),
                    banner=None if record["banner"] is None else folder / record["banner"])
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        return BrokenSong(folder, f"{folder}: the song cache's record does not hold together ({cut(str(exc), 80)})")


class _ListedSong:
    """The simfile of a listed song, read in full when one of its charts is first played (then kept)."""

    def __init__(self, folder: Path, simfile: Path) -> None:
        self.folder = folder
        self.simfile = simfile
        self._song: Song | None = None
        self._lock = threading.Lock()

    def chart(self, index: int, digest: str) -> Chart:
        """Chart ``index`` of the song as read now; SongLoadError when it is not the chart that was listed."""
        with self._lock:
            if self._song is None:
                self._song = load_song(self.folder)
        charts = self._song.charts
        if index < len(charts) and charts[index].digest == digest:
            return charts[index]
        raise SongLoadError(f"{self.simfile}: the steps changed since the song list was read; the song is read "
                            "again")


# -- the walk and the stamps ------------------------------------------------------------------------------------


def _walk(roots: Iterable[Path], known: dict[bytes, Any]) -> Iterator[_Found]:
    """Every song folder under ``roots`` once (the first way it is reached): ``root`` itself, its children and
    grandchildren that hold a simfile; a song folder's own subfolders are not searched. A folder the cache knows
    whose mtime is unchanged is a song folder still, so it is not listed."""
    seen: set[Path] = set()
    for root in roots:
        root = Path(root)
        top = _listing(root)
        if top is None:
            continue
        try:
            base = root.resolve()
        except (OSError, RuntimeError):
            continue
        for found, linked in _song_folders(root, top, known):
            where = found.folder.resolve() if linked else base / found.folder.relative_to(root)
            if where not in seen:
                seen.add(where)
                yield found


def _song_folders(root: Path, top: list[os.DirEntry], known: dict[bytes, Any]) -> Iterator[tuple[_Found, bool]]:
    """The song folders of one songs folder (its packs as ``pack_of`` names them), each with whether a link led
    there."""
    if _has_simfile(top):
        yield _Found(root, root, "", _mtime(root), _names(top)), False
        return
    for child in _dirs(top):
        found = _song_at(root, child, "", known)
        if found is not None:
            yield found, child.is_symlink()
            continue
        for song in _dirs(_listing(Path(child.path)) or []):
            found = _song_at(root, song, child.name, known)
            if found is not None:
                yield found, child.is_symlink() or song.is_symlink()


def _song_at(root: Path, entry: os.DirEntry, pack: str, known: dict[bytes, Any]) -> _Found | None:
    """The song folder at ``entry``, or None (no simfile in it, or unreadable)."""
    folder = Path(entry.path)
    try:
        mtime = entry.stat().st_mtime_ns
    except OSError:
        return None
    if known.get(_key(folder)) == mtime:
        return _Found(folder, root, pack, mtime, None)
    listing = _listing(folder)
    if listing is None or not _has_simfile(listing):
        return None
    return _Found(folder, root, pack, mtime, _names(listing))


def _relisted(item: _Found) -> _Found:
    """A known folder whose stamp no longer holds, listed now to be read."""
    listing = _listing(item.folder) or []
    return _Found(item.folder, item.root, item.pack, item.mtime, _names(listing))


def _listing(folder: Path) -> list[os.DirEntry] | None:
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
            if _is_simfile_name(e.name) and e.is_file():
                return True
        except OSError:
            continue
    return False


def _is_simfile_name(name: str) -> bool:
    return not name.startswith(".") and os.path.splitext(name)[1].lower() in SIMFILE_SUFFIXES


def _names(entries: list[os.DirEntry]) -> tuple[str, ...]:
    return tuple(e.name for e in entries)


def _mtime(folder: Path) -> int:
    try:
        return os.stat(folder).st_mtime_ns
    except OSError:
        return -1


def _stamp_of(folder: Path, mtime: int, names: Iterable[str]) -> list:
    """``[folder mtime, [[name, size, mtime], ...]]`` (-1s for a file that is not there)."""
    files = []
    for name in names:
        try:
            st = os.stat(folder / name)
            files.append([name, st.st_size, st.st_mtime_ns])
        except OSError:
            files.append([name, -1, -1])
    return [mtime, files]


def _stamp(folder: Path, mtime: int, cached: list) -> list | None:
    """The stamp of ``folder`` now, for the files a cached stamp names (None when that stamp is not one)."""
    try:
        return _stamp_of(folder, mtime, [str(name) for name, _, _ in cached[1]])
    except (TypeError, ValueError, IndexError):
        return None


def _cached_rows(cache: SongCache | None, warnings: list[str]) -> dict[bytes, tuple[bytes, list, dict]]:
    """The cache's rows with their JSON read; a row that does not read is left out (so read again)."""
    if cache is None:
        return {}
    try:
        raw = cache.rows()
    except Exception as exc:  # noqa: BLE001 - sqlite reading a page damaged since the check
        warnings.append(f"{cache.path}: cannot read the song cache ({cut(str(exc), 120)}); reading every song")
        return {}
    rows = {}
    for key, (root, stamp, record) in raw.items():
        try:
            stamp_v, record_v = json.loads(stamp), json.loads(record)
        except (TypeError, ValueError):
            continue
        if isinstance(stamp_v, list) and len(stamp_v) == 2 and isinstance(record_v, dict):
            rows[key] = (root, stamp_v, record_v)
    return rows


def _key(path: Path) -> bytes:
    """A path as the cache keys it: its real bytes."""
    return os.fsencode(path)


def _relative(folder: Path, path: Path | None) -> str | None:
    """``path`` as a name under ``folder`` (None when it is None or elsewhere)."""
    if path is None:
        return None
    try:
        return str(path.relative_to(folder))
    except ValueError:
        return None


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
    first whose title or folder name contains it, else None."""
    wanted = name.strip().casefold()
    if not wanted:
        return None
    names = [(song, (song.title.casefold(), song.name.casefold(), song.display_name.casefold())) for song in songs]
    for song, known in names:
        if wanted in known:
            return song
    for song, known in names:
        if any(wanted in text for text in known):
            return song
    return None
