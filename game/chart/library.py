"""The song library: scan StepMania song folders into playable songs and broken ones (with reasons)."""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

from game.chart.loader import SIMFILE_SUFFIXES, SongLoadError, load_song, music_warning
from game.chart.song import BrokenSong, Song
from game.messages import cut

__all__ = ["scan_songs", "find_song", "library_key", "pack_of"]


def scan_songs(dirs: Iterable[Path]) -> tuple[list[Song], list[BrokenSong]]:
    """Load every song under ``dirs`` (``<dir>/<pack>/<song>/`` or ``<dir>/<song>/``).

    Songs are sorted by pack, then title; broken ones (including songs whose audio file is
    missing, which cannot be played) come back with a one-line reason. Folders without a
    simfile are skipped silently, missing ``dirs`` too. Never raises for a bad song.
    """
    songs: list[tuple[tuple[str, str, str], Song]] = []
    broken: list[BrokenSong] = []
    seen: set[Path] = set()
    for root in dirs:
        for folder in _song_folders(Path(root)):
            key = folder.resolve()
            if key in seen:
                continue
            seen.add(key)
            result = _load(folder)
            if isinstance(result, BrokenSong):
                broken.append(result)
            else:
                songs.append((library_key(result, _pack_under(Path(root), folder) or ""), result))
    songs.sort(key=lambda item: item[0])
    broken.sort(key=lambda b: str(b.folder).casefold())
    return [song for _, song in songs], broken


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


def library_key(song: Song, pack: str) -> tuple[str, str, str]:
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


def _load(folder: Path) -> Song | BrokenSong:
    """One folder -> a playable Song, or a BrokenSong with its reason."""
    try:
        song = load_song(folder)
    except SongLoadError as exc:
        return BrokenSong(folder, str(exc))
    except Exception as exc:  # a bug or an OS oddity must not take the whole library down
        return BrokenSong(folder, f"{folder}: unexpected error: {cut(f'{type(exc).__name__}: {exc}')}")
    if song.music_path is None:
        return BrokenSong(folder, f"{song.simfile_path}: {music_warning(song)}")
    return song


def _song_folders(root: Path) -> Iterator[Path]:
    """``root`` itself, its children and grandchildren that hold a simfile (their packs: ``_pack_under``); a
    song folder's own subfolders are not searched."""
    if _has_simfile(root):
        yield root
        return
    for child in _subdirs(root):
        if _has_simfile(child):
            yield child
            continue
        for song in _subdirs(child):
            if _has_simfile(song):
                yield song


def _subdirs(folder: Path) -> list[Path]:
    """Visible subfolders, by name; an unreadable folder has none."""
    try:
        return sorted(p for p in folder.iterdir() if p.is_dir() and not p.name.startswith("."))
    except OSError:
        return []


def _has_simfile(folder: Path) -> bool:
    """Whether ``folder`` directly holds a .ssc or .sm file (hidden files do not count)."""
    try:
        return any(p.suffix.lower() in SIMFILE_SUFFIXES and not p.name.startswith(".") and p.is_file()
                   for p in folder.iterdir())
    except OSError:
        return False
