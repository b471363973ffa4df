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

import contextlib
import gc
import json
import os
import selectors
import subprocess
import sys
import threading
import time
from collections import deque
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from game.chart.loader import SIMFILE_SUFFIXES, SongLoadError, load_song, music_warning
from game.chart.notes import NOTE_COUNT_FIELDS
from game.chart.song import BrokenSong, Chart, Song
from game.chart.song_cache import SongCache
from game.messages import cut

__all__ = ["LOADER_VERSION", "LibraryScan", "ScanProgress", "find_song", "library_key", "pack_of", "read_song",
           "scan_songs"]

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
                found = list(_walk(self.roots, {key: mtime for key, (_, mtime, _) in rows.items()}))
                with self._lock:
                    self._progress = _replace(self._progress, found=len(found))
                hits, misses = [], []
                for item in found:
                    row = rows.get(item.key)
                    record = _still_holds(item, row[1], row[2]) if row is not None else None
                    if record is not None:
                        hits.append((item, record))
                    else:
                        misses.append(item if item.names is not None else _relisted(item))
                self._hand_over(hits, cached=True)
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

    def _read_all(self, misses: list[_Found]) -> Iterator[list[tuple[_Found, tuple[list, dict]]]]:
        """Each read song with its (stamp, record), a few at a time, in worker processes when there are many."""
        workers = self.workers if self.workers is not None else idle_cores()
        if workers < 2 or len(misses) < (PARALLEL_FROM if self.workers is None else 2):
            for item in misses:
                yield [(item, read_folder(item.path, item.names or ()))]
            return
        yield from _read_in_workers(misses, workers)

    def _store(self, pending: Sequence[tuple[_Found, tuple[list, dict]]], cache: SongCache | None) -> None:
        if cache is None:
            return
        try:
            cache.put([(item.key, _key(item.root), item.mtime, json.dumps([files, record]))
                       for item, (files, record) in pending])
        except Exception as exc:  # noqa: BLE001 - a full disk or a locked file must not stop the scan
            self.warnings.append(f"{cache.path}: cannot write the song cache ({cut(str(exc), 120)})")

    def _prune(self, cache: SongCache, rows: dict[bytes, tuple[bytes, Any, Any]], found: list[_Found]) -> None:
        """Drop the rows of folders no longer found under the songs folders scanned now."""
        roots = {_key(root) for root in self.roots}
        seen = {item.key for item in found}
        gone = [key for key, (root, _, _) in rows.items() if root in roots and key not in seen]
        if gone:
            try:
                cache.delete(gone)
            except Exception as exc:  # noqa: BLE001
                self.warnings.append(f"{cache.path}: cannot write the song cache ({cut(str(exc), 120)})")

    def _hand_over(self, items: list[tuple[_Found, dict]], cached: bool) -> None:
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
    item = _Found(os.fspath(folder), root, pack_of(folder, roots), _mtime(os.fspath(folder)),
                  _names(_listing(os.fspath(folder)) or []))
    files, record = read_folder(item.path, item.names or ())
    cache = SongCache.open(cache_path, LOADER_VERSION, warnings) if cache_path is not None else None
    if cache is not None:
        try:
            cache.put([(item.key, _key(item.root), item.mtime, json.dumps([files, record]))])
        except Exception as exc:  # noqa: BLE001
            warnings.append(f"{cache.path}: cannot write the song cache ({cut(str(exc), 120)})")
        finally:
            cache.close()
    return song_from_record(folder, record)


# -- reading folders (in worker processes or here) -------------------------------------------------------------


def idle_cores() -> int:
    """The cores not busy now (the count less the last minute's load average, rounded; at least 1): on a machine
    other programs keep busy, worker processes only take turns with them, so songs are read here."""
    cores = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except (OSError, AttributeError):
        load = 0.0
    return max(1, min(cores, int(cores - load + 0.5)))


def _read_in_workers(misses: list[_Found], count: int) -> Iterator[list[tuple[_Found, tuple[list, dict]]]]:
    """``read_folder`` of every song in ``count`` worker processes (``game.chart.scan_worker``), a chunk at a
    time each; a chunk whose worker died (killed, out of memory) is read here."""
    chunks = deque(misses[i:i + CHUNK] for i in range(0, len(misses), CHUNK))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(Path(__file__).resolve().parents[2]), *filter(None, [os.environ.get("PYTHONPATH")])])}
    procs = [subprocess.Popen([sys.executable, "-m", "game.chart.scan_worker"], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True, env=env)
             for _ in range(min(count, len(chunks)))]
    busy: dict[subprocess.Popen, list[_Found]] = {}
    selector = selectors.DefaultSelector()

    def send(proc: subprocess.Popen) -> None:
        chunk = chunks.popleft()
        busy[proc] = chunk
        with contextlib.suppress(OSError):  # a worker that is gone answers nothing, read below
            proc.stdin.write(json.dumps([[i.path, list(i.names or ())] for i in chunk]) + "\n")
            proc.stdin.flush()

    try:
        for proc in procs:
            selector.register(proc.stdout, selectors.EVENT_READ, proc)
            send(proc)
        while busy:
            for key, _ in selector.select():
                proc = key.data
                chunk = busy.pop(proc)
                try:
                    read = [(list(files), dict(record)) for files, record in json.loads(proc.stdout.readline())]
                    if len(read) != len(chunk):
                        raise ValueError("an answer of another length")
                    alive = True
                except (TypeError, ValueError):  # the worker died, or said something else: no more work for it
                    selector.unregister(proc.stdout)
                    read, alive = [read_folder(i.path, i.names or ()) for i in chunk], False
                yield list(zip(chunk, read, strict=True))
                if chunks and alive:
                    send(proc)
            if not busy:  # every worker left with work still to do: the rest here
                while chunks:
                    chunk = chunks.popleft()
                    yield [(i, read_folder(i.path, i.names or ())) for i in chunk]
    finally:
        selector.close()
        for proc in procs:
            with contextlib.suppress(OSError):
                proc.stdin.close()
        for proc in procs:
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            proc.stdout.close()


def read_folder(path: str, names: Iterable[str]) -> tuple[list, dict]:
    """The stamp of the files (the simfiles', taken before they are read, and the audio file's) and the record of
    one song folder; never raises."""
    folder = Path(path)
    stamp = _files_stamp(path, sorted(name for name in names if _is_simfile_name(name)))
    try:
        song = load_song(folder)
    except SongLoadError as exc:
        return stamp, {"broken": str(exc)}
    except Exception as exc:  # noqa: BLE001 - a bug or an OS oddity must not take the whole library down
        return stamp, {"broken": f"{folder}: unexpected error: {cut(f'{type(exc).__name__}: {exc}')}"}
    if song.music_path is None:
        return stamp, {"broken": f"{song.simfile_path}: {music_warning(song)}"}
    music = _relative(folder, song.music_path)
    stamp += _files_stamp(path, [music] if music is not None else [])
    return stamp, song_record(song)


def song_record(song: Song) -> dict:
    """What the cache keeps of a song: the wheel's fields and each chart's counts and digest (JSON types)."""
    folder = song.folder
    return {"title": song.title, "artist": song.artist, "simfile": _relative(folder, song.simfile_path),
            "music": _relative(folder, song.music_path), "banner": _relative(folder, song.banner),
            "bpm": list(song.bpm_range), "length": song.length_s, "sample": [song.sample_start, song.sample_length],
            "stage": song.stage, "warnings": list(song.warnings),
            "charts": [[c.difficulty, c.meter, c.description, list(c.unsupported),
                        [getattr(c.counts, name) for name in NOTE_COUNT_FIELDS], c.digest] for c in song.charts]}


def song_from_record(folder: Path, record: dict) -> Song | BrokenSong:
    """The song a record lists, its charts read from the simfile when first played; a record that does not
    hold together is a BrokenSong saying so."""
    if "broken" in record:
        return BrokenSong(folder, str(record["broken"]))
    try:
        listed = _ListedSong(folder, folder / record["simfile"])
        charts = tuple(_listed_chart(entry, listed, i) for i, entry in enumerate(record["charts"]))
        if not charts:
            raise ValueError("no charts")
        bpm, sample = record["bpm"], record["sample"]
        return Song.listed(
            title=_text(record["title"]), artist=_text(record["artist"]), folder=folder, simfile_path=listed.simfile,
            music_path=None if record["music"] is None else folder / _text(record["music"]),
            bpm_range=(_float(bpm[0]), _float(bpm[1])), length_s=_float(record["length"]),
            sample_start=_float(sample[0]), sample_length=_float(sample[1]),
            stage=None if record["stage"] is None else _text(record["stage"]), charts=charts,
            warnings=tuple(map(_text, record["warnings"])),
            banner=None if record["banner"] is None else folder / _text(record["banner"]))
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        return BrokenSong(folder, f"{folder}: the song cache's record does not hold together ({cut(str(exc), 80)})")


def _listed_chart(entry: list, listed: _ListedSong, index: int) -> Chart:
    difficulty, meter, description, unsupported, counts, digest = entry
    if type(meter) is not int or len(counts) != len(NOTE_COUNT_FIELDS) or any(type(c) is not int for c in counts):
        raise ValueError(f"chart {index + 1}: its meter or counts are not whole numbers")
    return Chart.listed(_text(difficulty), meter, _text(description), tuple(map(_text, unsupported)), tuple(counts),
                        _text(digest), listed, index)


def _text(value: Any) -> str:
    if type(value) is not str:
        raise TypeError(f"{value!r:.40} is not text")
    return value


def _float(value: Any) -> float:
    if type(value) is not float and type(value) is not int:
        raise TypeError(f"{value!r:.40} is not a number")
    return float(value)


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


def _walk(roots: Iterable[Path], known: dict[bytes, int]) -> Iterator[_Found]:
    """Every song folder under ``roots`` once (the first way it is reached): ``root`` itself, its children and
    grandchildren that hold a simfile; a song folder's own subfolders are not searched. A folder the cache knows
    whose mtime is unchanged is a song folder still, so it is not listed."""
    seen: set[str] = set()
    for root in roots:
        root = Path(root)
        top = _listing(os.fspath(root))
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


def _song_folders(root: Path, top: list[os.DirEntry], known: dict[bytes, int]) -> Iterator[tuple[_Found, bool]]:
    """The song folders of one songs folder (its packs as ``pack_of`` names them), each with whether a link led
    there."""
    if _has_simfile(top):
        path = os.fspath(root)
        yield _Found(path, root, "", _mtime(path), _names(top)), False
        return
    for child in _dirs(top):
        found = _song_at(root, child, "", known)
        if found is not None:
            yield found, child.is_symlink()
            continue
        for song in _dirs(_listing(child.path) or []):
            found = _song_at(root, song, child.name, known)
            if found is not None:
                yield found, child.is_symlink() or song.is_symlink()


def _song_at(root: Path, entry: os.DirEntry, pack: str, known: dict[bytes, int]) -> _Found | None:
    """The song folder at ``entry``, or None (no simfile in it, or unreadable)."""
    try:
        mtime = entry.stat().st_mtime_ns
    except OSError:
        return None
    if known.get(os.fsencode(entry.path)) == mtime:
        return _Found(entry.path, root, pack, mtime, None)
    listing = _listing(entry.path)
    if listing is None or not _has_simfile(listing):
        return None
    return _Found(entry.path, root, pack, mtime, _names(listing))


def _relisted(item: _Found) -> _Found:
    """A known folder whose stamp no longer holds, listed now to be read."""
    return _Found(item.path, item.root, item.pack, item.mtime, _names(_listing(item.path) or []))


def _listing(folder: str) -> list[os.DirEntry] | None:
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


def _mtime(path: str) -> int:
    try:
        return os.stat(path).st_mtime_ns
    except OSError:
        return -1


def _files_stamp(path: str, names: Iterable[str]) -> list:
    """``[[name, size, mtime], ...]`` of files in folder ``path`` (-1s for one that is not there)."""
    files = []
    for name in names:
        try:
            st = os.stat(os.path.join(path, name))
            files.append([name, st.st_size, st.st_mtime_ns])
        except OSError:
            files.append([name, -1, -1])
    return files


def _still_holds(item: _Found, mtime: int, data: str) -> dict | None:
    """The cached record of ``item`` when its row's stamp still holds (folder mtime, then each file's size and
    mtime), else None (so the song is read again)."""
    if mtime != item.mtime:
        return None
    try:
        files, record = json.loads(data)
        if not isinstance(record, dict) or _files_stamp(item.path, [name for name, _, _ in files]) != files:
            return None
    except (TypeError, ValueError):
        return None
    return record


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


def _relative(folder: Path, path: Path | None) -> str | None:
    """``path`` as a name under ``folder`` (None when it is None or elsewhere)."""
    if path is None:
        return None
    try:
        return str(path.relative_to(folder))
    except ValueError:
        return None


@contextlib.contextmanager
def _gc_paused() -> Iterator[None]:
    """The cyclic garbage collector off for a while (reference counting still frees what is dropped)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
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
