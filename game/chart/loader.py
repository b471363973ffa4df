"""Load one StepMania song folder (.ssc/.sm) into a :class:`Song` with its dance-single charts.

Every problem that makes a song unusable raises :class:`SongLoadError` with one line
``"<simfile>: <problem>"`` (cut to a sane length); softer problems (a missing audio file, dropped note
types, odd tags) become ``Song.warnings`` / ``Chart.unsupported`` and the caller decides. Charts are read as
StepMania reads them (``game.chart.notedata``, ``game.chart.timing_tags``): what it adjusts (a wide row, an
unknown character, a lone hold head, a note off its 1/48-beat grid, a negative .ssc BPM) is one warning line, never
a rejection. Every number comes through ``game.chart.fields`` (so ``game.numeric``), and every file through
``game.paths.inside``.
"""

from __future__ import annotations

import functools
import os
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import numpy as np
import soundfile
from simfile.ssc import SSCChart, SSCSimfile
from simfile.types import Chart as SimfileChart
from simfile.types import Simfile

from game.chart import notedata
from game.chart.fields import (
    MAX_BPM,
    MAX_SECONDS,
    soft_number,
)
from game.chart.notedata import ROWS_PER_BEAT, read_note_data
from game.chart.notes import PANELS, NoteKind, NoteTrack
from game.chart.ogg import vorbis_seconds
from game.chart.preview_window import DEFAULT_SAMPLE_LENGTH, sample_window
from game.chart.reading import SimfileProblem, read_simfile
from game.chart.scroll import ChartScroll
from game.chart.song import Chart, Song
from game.chart.song_images import song_images
from game.chart.timing import TimingMap
from game.chart.timing_tags import TimingTagError, chart_scroll, fake_ranges, timing_map
from game.messages import cut, quoted
from game.names import native_path
from game.paths import PathRefused, inside

__all__ = ["SongLoadError", "load_song", "music_warning", "SIMFILE_SUFFIXES", "AUDIO_SUFFIXES"]

SIMFILE_SUFFIXES = (".ssc", ".sm")  # in order of preference
AUDIO_SUFFIXES = (".ogg", ".oga", ".mp3", ".wav", ".flac", ".opus")
DIFFICULTIES = ("Beginner", "Easy", "Medium", "Hard", "Challenge", "Edit")
# Old names StepMania still reads (its OldStyleStringToDifficulty).
_DIFFICULTY_ALIASES = {
    "basic": "Easy", "light": "Easy", "another": "Medium", "trick": "Medium", "standard": "Medium",
    "difficult": "Medium", "ssr": "Hard", "maniac": "Hard", "heavy": "Hard", "smaniac": "Challenge",
    "expert": "Challenge", "oni": "Challenge",
}  # fmt: skip
_HITTABLE = (NoteKind.TAP, NoteKind.HOLD, NoteKind.ROLL, NoteKind.LIFT)
_KINDS = {"1": NoteKind.TAP, "M": NoteKind.MINE, "L": NoteKind.LIFT, "F": NoteKind.FAKE, "2": NoteKind.HOLD,
          "4": NoteKind.ROLL}
_HITTABLE_KIND = np.zeros(8, dtype=bool)
_HITTABLE_KIND[list(_HITTABLE)] = True
_KIND_OF_CODE = np.zeros(256, dtype=np.int8)  # a note character's code point -> its NoteKind (0: dropped)
for _char, _kind in _KINDS.items():
    _KIND_OF_CODE[ord(_char)] = _kind
# What StepMania changes as it reads note data (game.chart.notedata), each said in one warning line.
_ADJUSTED = (
    (notedata.WIDE_ROWS, "row(s) wider than {cols} columns: their first {cols} characters are read"),
    (notedata.UNKNOWN, "unknown note character(s) read as empty"),
    (notedata.SNAPPED, "note(s) off the 1/48-beat grid (measures of odd row counts) moved to the nearest 1/48 beat"),
    (notedata.LONE_HEADS, "hold head(s) without a tail removed"),
    (notedata.REPLACED, "note(s) rounded onto the row of a later note of their column, which replaces them"),
)
# Chart keys that make an .ssc (v0.7+) chart use its own timing (as simfile's timing_source does).
_CHART_TIMING_KEYS = ("BPMS", "STOPS", "DELAYS", "TIMESIGNATURES", "TICKCOUNTS", "COMBOS", "WARPS",
                      "SPEEDS", "SCROLLS", "FAKES", "LABELS")
_MUSIC_MISSING = ("audio file ", "no audio file")  # how music warnings start (see music_warning)
# The image tags of a song folder, by the kind song_images names them.
_IMAGE_TAGS = {"banner": "BANNER", "background": "BACKGROUND", "jacket": "JACKET", "cdimage": "CDIMAGE",
               "disc": "DISCIMAGE", "cdtitle": "CDTITLE"}
# Grouping notes (simfile's Fraction-based iterators) costs ~15 us a note here: a 4 MB file holds 780,000 notes
# and took 13 s. Real simfiles have a few thousand notes a chart, long marathons a few tens of thousands.
MAX_NOTES = 200_000
_NOTE_CHARS = "".join(sorted(notedata.NOTE_CHARS))  # counted against MAX_NOTES before the notes are read


class SongLoadError(Exception):
    """A song folder cannot be loaded; the message is ``"<file>: <problem>"``."""


def load_song(folder: Path) -> Song:
    """Load the simfile in ``folder`` (.ssc preferred over .sm) into a :class:`Song`."""
    folder = Path(folder)
    listing = _Listing(folder)
    path, warnings = _pick_simfile(listing)
    try:
        if path.name not in listing.plain:  # a plain file listed in the folder is inside it
            _inside_song(folder, path.name, "the simfile")
        sim, encoding = read_simfile(path)
        if encoding != "utf-8":
            warnings.append(f"text decoded as {encoding}")
        return _build_song(listing, path, sim, warnings)
    except (_Problem, SimfileProblem) as problem:
        raise SongLoadError(f"{path}: {cut(str(problem))}") from None


def music_warning(song: Song) -> str:
    """Why ``song.music_path`` is None, as the loader recorded it."""
    return next((w for w in song.warnings if w.startswith(_MUSIC_MISSING)), "no audio file")


class _Problem(Exception):
    """Internal: a problem with the simfile being loaded (wrapped into SongLoadError)."""


class _Listing:
    """A song folder's entries, listed once: the plain files (no links, so inside the folder), the rest by name."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        try:
            with os.scandir(folder) as entries:
                found = [(e.name, e.is_file(follow_symlinks=False), e.is_symlink()) for e in entries]
        except OSError as exc:
            raise SongLoadError(f"{folder}: cannot list folder ({exc.strerror or exc})") from None
        self.names = sorted(name for name, _, _ in found)
        self.plain = {name for name, plain, _ in found if plain}
        self.links = {name for name, _, link in found if link}

    def is_file(self, name: str) -> bool:
        """Whether ``name`` (listed) is a file, a link to one counted."""
        return name in self.plain or (name in self.links and (self.folder / name).is_file())

    def song_files(self) -> list[Path]:
        """The files inside the song folder (``_song_file``), by name."""
        return [self.folder / name for name in self.names
                if name in self.plain or (name in self.links and _song_file(self.folder, name) is not None)]


def _pick_simfile(listing: _Listing) -> tuple[Path, list[str]]:
    """The folder's simfile: .ssc over .sm, the first by name if there are several."""
    names = [name for name in listing.names if not name.startswith(".")]
    for suffix in SIMFILE_SUFFIXES:
        found = [name for name in names if Path(name).suffix.lower() == suffix and listing.is_file(name)]
        if found:
            extra = [f"several {suffix} files; using {found[0]}"] if len(found) > 1 else []
            return listing.folder / found[0], extra
    raise SongLoadError(f"{listing.folder}: no .ssc or .sm file")


def _build_song(listing: _Listing, path: Path, sim: Simfile, warnings: list[str]) -> Song:
    """Charts first (they can reject the song), then metadata and the audio file."""
    folder = listing.folder
    charts: list[Chart] = []

    @functools.cache
    def song_timing() -> TimingMap:  # built once, and only if some chart uses the song's timing
        return _timing(sim, "", warnings)

    @functools.cache
    def song_scroll() -> ChartScroll:  # the song's #SCROLLS/#SPEEDS, read (and warned about) once
        return _scroll(sim, song_timing(), "", warnings)

    steps = [c for c in sim.charts if (c.stepstype or "").strip().lower() == "dance-single"]
    if not steps:
        raise _Problem(f"no dance-single charts (found {len(sim.charts)} chart(s) of other types)")
    notes = sum((c.notes or "").count(char) for c in steps for char in _NOTE_CHARS)
    if notes > MAX_NOTES:
        raise _Problem(f"{notes:,} notes in the dance-single charts; the limit is {MAX_NOTES:,} "
                       "(real charts have a few thousand)")
    for chart in steps:
        built = _build_chart(sim, chart, song_timing, song_scroll, warnings)
        if built is not None:
            charts.append(built)
    if not charts:
        raise _Problem("no dance-single chart has any notes")
    charts.sort(key=lambda c: (DIFFICULTIES.index(c.difficulty), c.meter, c.description))

    music_path = _resolve_music(listing, (sim.music or "").strip(), warnings)
    last_note = length = max((float(c.notes.end_time.max()) for c in charts), default=0.0)
    music_s = None
    if music_path is not None:
        try:
            music_s = vorbis_seconds(music_path)
            if music_s is None:
                music_s = float(soundfile.info(native_path(music_path)).duration)
            length = max(length, music_s)
        except (RuntimeError, OSError, ValueError) as exc:
            warnings.append(f"cannot read the length of {music_path.name} ({cut(str(exc), 120)})")
    stage = (sim.get("CAM2DANCESTAGE") or "").strip() or None
    # The song's own timing when some chart uses it (read already), else the first chart's (split timing).
    timing = song_timing() if song_timing.cache_info().currsize else charts[0].timing
    sample_start, sample_length = sample_window(
        _number(sim.samplestart, 0.0, "#SAMPLESTART", warnings),
        _number(sim.samplelength, DEFAULT_SAMPLE_LENGTH, "#SAMPLELENGTH", warnings),
        music_s if music_s is not None else length, timing, last_note)
    files = listing.song_files()
    banner, background = song_images(files, {kind: _tagged_file(listing, files, sim.get(tag))
                                             for kind, tag in _IMAGE_TAGS.items()})
    return Song(
        title=(sim.title or "").strip() or folder.name,
        artist=(sim.artist or "").strip(),
        folder=folder,
        simfile_path=path,
        music_path=music_path,
        bpm_range=_bpm_range(sim.displaybpm, charts),
        length_s=length,
        sample_start=sample_start,
        sample_length=sample_length,
        stage=stage,
        charts=tuple(charts),
        warnings=tuple(warnings),
        banner=banner,
        background=background,
    )


def _build_chart(sim: Simfile, chart: SimfileChart, song_timing: Callable[[], TimingMap],
                 song_scroll: Callable[[], ChartScroll], warnings: list[str]) -> Chart | None:
    """One dance-single chart, or None (with a warning) when it has no notes."""
    difficulty = _difficulty(chart.difficulty)
    description = (chart.description or chart.get("CHARTNAME") or "").strip()
    label = f"{difficulty} chart" + (f" {quoted(description)}" if description else "")
    notes_text = chart.notes or ""
    if not notes_text.strip():
        warnings.append(f"{label} has no note data; skipped")
        return None
    read = read_note_data(notes_text, PANELS)
    if read.short_row is not None:
        row, measure = read.short_row
        raise _Problem(f"{label}: truncated note data: row {quoted(row)} in measure {measure} has {len(row):,} "
                       f"columns, expected {PANELS}")

    owner = _timing_owner(sim, chart)
    if owner is chart and (chart.get("BPMS") or "").strip():
        timing = _timing(chart, f"{label}: ", warnings)
    else:
        if owner is chart:
            warnings.append(f"{label} has its own timing but no #BPMS; using the song's timing")
            owner = sim
        timing = song_timing()
    ssc = isinstance(sim, SSCSimfile)
    if not ssc:
        scroll = ChartScroll()
    else:
        scroll = song_scroll() if owner is sim else _scroll(owner, timing, f"{label}: ", warnings)
    unsupported = [f"{tag} ignored (StepMania reads it from .ssc files only)" for tag in ("SPEEDS", "SCROLLS")
                   if not ssc and _changes(owner.get(tag))]
    if (owner.get("ATTACKS") or chart.get("ATTACKS") or "").strip():
        unsupported.append("ATTACKS ignored")
    try:
        fakes = fake_ranges(owner.get("FAKES"), "" if owner is sim else f"{label}: ")
    except TimingTagError as exc:
        raise _Problem(str(exc)) from None
    track, dropped = _note_track(read, timing, fakes)
    warnings += [f"{label}: {read.adjusted[key]:,} {what.format(cols=PANELS)} (as StepMania does)"
                 for key, what in _ADJUSTED if read.adjusted[key]]
    if len(track) == 0:
        warnings.append(f"{label} has no notes; skipped")
        return None
    _check_note_times(track, label)
    if not _HITTABLE_KIND[track.kind].any():
        warnings.append(f"{label} has nothing to hit (every note is in a warp or a fake segment); skipped")
        return None
    unsupported += [f"{what} x{count}" for what, count in sorted(dropped.items())]
    return Chart(difficulty=difficulty, meter=_meter(chart.meter), description=description,
                 notes=track, timing=timing, unsupported=tuple(unsupported), scroll=scroll)


def _timing_owner(sim: Simfile, chart: SimfileChart) -> Simfile | SimfileChart:
    """The chart for .ssc v0.7+ charts with any timing tag (split timing), else the simfile."""
    if not isinstance(sim, SSCSimfile):
        return sim
    version = soft_number(sim.version or "0") or 0.0
    if version >= 0.7 and any((chart.get(key) or "").strip() for key in _CHART_TIMING_KEYS):
        return chart
    return sim


def _timing(owner: Simfile | SimfileChart, where: str, warnings: list[str]) -> TimingMap:
    """The timing of a chart or the song (game.chart.timing_tags); .ssc and .sm read negative numbers apart."""
    try:
        return timing_map(owner, where, isinstance(owner, SSCSimfile | SSCChart), warnings)
    except TimingTagError as exc:
        raise _Problem(str(exc)) from None


def _scroll(owner: Simfile | SimfileChart, timing: TimingMap, where: str, warnings: list[str]) -> ChartScroll:
    """The chart's #SCROLLS and #SPEEDS (game.chart.timing_tags)."""
    try:
        return chart_scroll(owner, timing, where, warnings)
    except ValueError as exc:  # a speed at a time that overflows: the timing was checked, so a last guard
        raise _Problem(f"{where}#SPEEDS: {exc}") from None


def _check_note_times(track: NoteTrack, label: str) -> None:
    """Refuse a chart whose notes come more than a day from the start (a BPM of 0.0001, say)."""
    far = np.maximum(np.abs(track.time), np.abs(track.end_time)) > MAX_SECONDS
    if far.any():
        i = int(np.argmax(far))
        raise _Problem(f"{label}: the note at beat {track.beat[i]:g} comes at {track.time[i]:.3g} s, more than a "
                       f"day ({MAX_SECONDS:,.0f} s) into the song, which makes no musical sense")


def _note_track(read: notedata.ReadNotes, timing: TimingMap, fakes: list[tuple[float, float]]
                ) -> tuple[NoteTrack, Counter[str]]:
    """Read notes -> NoteTrack with one vectorised beat->seconds conversion; counts what was dropped."""
    dropped: Counter[str] = Counter()
    if read.adjusted[notedata.LONE_TAILS]:
        dropped["hold tail without head"] = read.adjusted[notedata.LONE_TAILS]
    keysounds = int((read.code == ord("K")).sum())
    if keysounds:
        dropped["keysound"] = keysounds
    keep_kind = _KIND_OF_CODE[read.code]
    known = keep_kind != 0
    n = int(known.sum())
    beats = np.concatenate([read.row[known], read.tail_row[known]]) / ROWS_PER_BEAT
    times = np.asarray(timing.seconds_at(beats))
    kinds = keep_kind[known]
    live = np.asarray(timing.hittable(beats[:n]))
    for start, length in fakes:
        live &= ~((beats[:n] >= start) & (beats[:n] < start + length))
    # StepMania fakes what it cannot judge; a fake mine would draw as an arrow, so drop it.
    dead_mines = ~live & (kinds == NoteKind.MINE)
    if dead_mines.any():
        dropped["mine in a warp or fake segment"] += int(dead_mines.sum())
    kinds[~live] = NoteKind.FAKE
    keep = ~dead_mines
    time, end_time = times[:n][keep], times[n:][keep]
    beat_a, end_beat = beats[:n][keep], beats[n:][keep]
    panel_a, kinds = read.column[known][keep], kinds[keep]
    if len(time) < 2 or (time[1:] >= time[:-1]).all():  # the notes come by (beat, panel): sorted already
        step = np.concatenate(([0], beat_a[1:] != beat_a[:-1]))
        return NoteTrack(time, beat_a, end_time, end_beat, panel_a, kinds, np.cumsum(step).astype(np.int32)), dropped
    order = np.lexsort((panel_a, beat_a, time))
    rows = np.unique(beat_a[order], return_inverse=True)[1].astype(np.int32)
    track = NoteTrack(time[order], beat_a[order], end_time[order], end_beat[order], panel_a[order],
                      kinds[order], rows)
    return track, dropped


def _changes(text: str | None) -> bool:
    """Whether a #SPEEDS/#SCROLLS list changes anything (any factor other than 1, or one not a number)."""
    for entry in (text or "").split(","):
        parts = entry.split("=")
        if len(parts) >= 2 and soft_number(parts[1]) != 1.0:
            return True
    return False


def _inside_song(folder: Path, name: str, what: str) -> None:
    """Refuse ``name`` unless it stays inside the song folder (the one rule of ``game.paths``)."""
    try:
        inside(folder, name, "the song folder")
    except PathRefused as refused:
        raise _Problem(f"{what} {quoted(name)} {refused}") from None


def _song_file(folder: Path, name: str) -> Path | None:
    """``folder / name`` when it is a file inside the song folder."""
    try:
        inside(folder, name, "the song folder")
        return folder / name if (folder / name).is_file() else None
    except (PathRefused, OSError):  # OSError: a name too long for the file system
        return None


def _resolve_music(listing: _Listing, name: str, warnings: list[str]) -> Path | None:
    """#MUSIC (matched case-insensitively, as on Windows), else the folder's only audio file; never outside.

    The warning that says why there is no music starts with "audio file" (see :func:`music_warning`)."""
    files = listing.song_files()
    why = "not found"
    if name:
        try:
            found = _named_file(listing, files, name)
        except PathRefused as refused:
            why = str(refused)
        else:
            if found is not None:
                return found
    audio = [p for p in files if p.suffix.lower() in AUDIO_SUFFIXES and not p.name.startswith(".")]
    if len(audio) == 1:
        if name:
            warnings.append(f"#MUSIC {quoted(name)} {why}; using {audio[0].name}")
        return audio[0]
    if name:
        warnings.append(f"audio file {quoted(name)} {why}" + ("; refused" if why != "not found" else ""))
    elif audio:
        warnings.append(f"no audio file chosen: #MUSIC is empty and there are {len(audio)} candidates")
    else:
        warnings.append("no audio file: #MUSIC is empty and the folder has none")
    return None


def _tagged_file(listing: _Listing, files: list[Path], name: str | None) -> Path | None:
    """The file an image tag (#BANNER, #BACKGROUND, ...) names when it is there inside the song folder, else None
    (an image is checked when it is drawn)."""
    name = (name or "").strip()
    if not name:
        return None
    try:
        return _named_file(listing, files, name)
    except (PathRefused, OSError):
        return None


def _named_file(listing: _Listing, files: list[Path], name: str) -> Path | None:
    """The file a tag names (#MUSIC, #BANNER, ...): itself, else the folder's file of its name in any case; None when
    neither is there; PathRefused when the name leads outside the folder."""
    if name in listing.plain:  # the common case: a plain file of the folder, inside it by being listed there
        return listing.folder / name
    inside(listing.folder, name, "the song folder")
    exact = _song_file(listing.folder, name)
    if exact is not None:
        return exact
    wanted = name.replace("\\", "/").rsplit("/", 1)[-1].lower()
    return next((p for p in files if p.name.lower() == wanted), None)


def _bpm_range(display: str | None, charts: list[Chart]) -> tuple[float, float]:
    """#DISPLAYBPM when it is one or two numbers, else the min/max positive BPM of the charts."""
    parts = [p.strip() for p in (display or "").split(":") if p.strip()]
    values = [soft_number(p, 0.0, MAX_BPM) for p in parts]
    if values and len(values) <= 2 and all(v is not None and v > 0 for v in values):
        return min(values), max(values)  # type: ignore[type-var]
    bpms = [v for c in charts for _, v in c.timing.bpms if v > 0]
    return (min(bpms), max(bpms)) if bpms else (0.0, 0.0)


def _difficulty(text: str | None) -> str:
    """StepMania's difficulty name; unknown names become Edit."""
    key = (text or "").strip().lower()
    for name in DIFFICULTIES:
        if key == name.lower():
            return name
    return _DIFFICULTY_ALIASES.get(key, "Edit")


def _meter(text: str | None) -> int:
    """The chart's meter; 0 when missing, not a number, negative or past any real scale."""
    value = soft_number((text or "0").strip(), hi=1_000_000.0)
    return 0 if value is None else max(0, int(value))


def _number(text: str | None, default: float, tag: str, warnings: list[str]) -> float:
    """A non-negative float tag, or ``default`` (with a warning when it is garbage)."""
    if not (text or "").strip():
        return default
    value = soft_number(text, 0.0, MAX_SECONDS)
    if value is None:
        warnings.append(f"{tag} {quoted(text or '')} is not a valid number; using {default:g}")
        return default
    return value
