"""What the song cache keeps of a song folder (its record) and the listed song a record makes: the wheel's fields
and each chart's counts and digest; a listed chart reads its notes from the simfile when first played."""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from game.chart.loader import SongLoadError, load_song, music_warning
from game.chart.notes import NOTE_COUNT_FIELDS
from game.chart.song import BrokenSong, Chart, Song
from game.chart.song_walk import files_stamp, is_simfile_name
from game.messages import cut

__all__ = ["read_folder", "song_from_record", "song_record"]


def read_folder(path: str, names: Iterable[str], load: Callable[[Path], Song] = load_song) -> tuple[list, dict]:
    """The stamp of the files (the simfiles', taken before they are read, and the audio file's) and the record of
    one song folder, read by ``load``; never raises."""
    folder = Path(path)
    stamp = files_stamp(path, sorted(name for name in names if is_simfile_name(name)))
    try:
        song = load(folder)
    except SongLoadError as exc:
        return stamp, {"broken": str(exc)}
    except Exception as exc:  # noqa: BLE001 - a bug or an OS oddity must not take the whole library down
        return stamp, {"broken": f"{folder}: unexpected error: {cut(f'{type(exc).__name__}: {exc}')}"}
    if song.music_path is None:
        return stamp, {"broken": f"{song.simfile_path}: {music_warning(song)}"}
    music = _relative(folder, song.music_path)
    stamp += files_stamp(path, [music] if music is not None else [])
    return stamp, song_record(song)


def song_record(song: Song) -> dict:
    """What the cache keeps of a song: the wheel's fields and each chart's counts and digest (JSON types)."""
    folder = song.folder
    return {"title": song.title, "artist": song.artist, "simfile": _relative(folder, song.simfile_path),
            "music": _relative(folder, song.music_path), "banner": _relative(folder, song.banner),
            "background": _relative(folder, song.background),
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
            banner=_file(folder, record["banner"]), background=_file(folder, record["background"]))
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        return BrokenSong(folder, f"{folder}: the song cache's record does not hold together ({cut(str(exc), 80)})")


def _listed_chart(entry: list, listed: _ListedSong, index: int) -> Chart:
    difficulty, meter, description, unsupported, counts, digest = entry
    counts = tuple(map(int, counts))  # TypeError or ValueError for what is not a number
    if type(meter) is not int or len(counts) != len(NOTE_COUNT_FIELDS):
        raise ValueError(f"chart {index + 1}: its meter or counts are not whole numbers")
    return Chart.listed(_text(difficulty), meter, _text(description),
                        tuple(map(_text, unsupported)) if unsupported else (), counts, _text(digest), listed, index)


def _file(folder: Path, name: Any) -> Path | None:
    return None if name is None else folder / _text(name)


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


def _relative(folder: Path, path: Path | None) -> str | None:
    """``path`` as a name under ``folder`` (None when it is None or elsewhere)."""
    if path is None:
        return None
    try:
        return str(path.relative_to(folder))
    except ValueError:
        return None
