"""Load one StepMania song folder (.ssc/.sm) into a :class:`Song` with its dance-single charts.

Every problem that makes a song unusable raises :class:`SongLoadError` with one line
``"<simfile>: <problem>"`` (cut to a sane length); softer problems (a missing audio file, dropped note
types, odd tags) become ``Song.warnings`` / ``Chart.unsupported`` and the caller decides. Every number
comes through ``game.chart.fields`` (so ``game.numeric``), and every file through ``game.paths.inside``.
"""

from __future__ import annotations

import functools
import re
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import numpy as np
import soundfile
from simfile.notes import NoteData, NoteType
from simfile.notes.group import NoteWithTail, OrphanedNotes, group_notes
from simfile.ssc import SSCSimfile
from simfile.types import Chart as SimfileChart
from simfile.types import Simfile

from game.chart.fields import (
    MAX_BEAT,
    MAX_BPM,
    MAX_SECONDS,
    FieldError,
    beat_values,
    soft_number,
    tag_number,
)
from game.chart.notes import PANELS, NoteKind, NoteTrack
from game.chart.reading import SimfileProblem, read_simfile
from game.chart.song import Chart, Song
from game.chart.timing import TimingMap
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
_KINDS = {NoteType.TAP: NoteKind.TAP, NoteType.MINE: NoteKind.MINE, NoteType.LIFT: NoteKind.LIFT,
          NoteType.FAKE: NoteKind.FAKE, NoteType.HOLD_HEAD: NoteKind.HOLD, NoteType.ROLL_HEAD: NoteKind.ROLL}
_ROW_CHARS = frozenset("0" + "".join(t.value for t in NoteType))
_KEYSOUND = re.compile(r"\[\d+\]")
# Chart keys that make an .ssc (v0.7+) chart use its own timing (as simfile's timing_source does).
_CHART_TIMING_KEYS = ("BPMS", "STOPS", "DELAYS", "TIMESIGNATURES", "TICKCOUNTS", "COMBOS", "WARPS",
                      "SPEEDS", "SCROLLS", "FAKES", "LABELS")
_MUSIC_MISSING = ("audio file ", "no audio file")  # how music warnings start (see music_warning)
DEFAULT_SAMPLE_LENGTH = 12.0
# Grouping notes (simfile's Fraction-based iterators) costs ~15 us a note here: a 4 MB file holds 780,000 notes
# and took 13 s. Real simfiles have a few thousand notes a chart, long marathons a few tens of thousands.
MAX_NOTES = 200_000
_NOTE_CHARS = "".join(t.value for t in NoteType)


class SongLoadError(Exception):
    """A song folder cannot be loaded; the message is ``"<file>: <problem>"``."""


def load_song(folder: Path) -> Song:
    """Load the simfile in ``folder`` (.ssc preferred over .sm) into a :class:`Song`."""
    folder = Path(folder)
    path, warnings = _pick_simfile(folder)
    try:
        _inside_song(folder, path.name, "the simfile")
        sim, encoding = read_simfile(path)
        if encoding != "utf-8":
            warnings.append(f"text decoded as {encoding}")
        return _build_song(folder, path, sim, warnings)
    except (_Problem, SimfileProblem) as problem:
        raise SongLoadError(f"{path}: {cut(str(problem))}") from None


def music_warning(song: Song) -> str:
    """Why ``song.music_path`` is None, as the loader recorded it."""
    return next((w for w in song.warnings if w.startswith(_MUSIC_MISSING)), "no audio file")


class _Problem(Exception):
    """Internal: a problem with the simfile being loaded (wrapped into SongLoadError)."""


def _pick_simfile(folder: Path) -> tuple[Path, list[str]]:
    """The folder's simfile: .ssc over .sm, the first by name if there are several."""
    try:
        files = sorted(p for p in folder.iterdir() if p.is_file() and not p.name.startswith("."))
    except OSError as exc:
        raise SongLoadError(f"{folder}: cannot list folder ({exc.strerror or exc})") from None
    for suffix in SIMFILE_SUFFIXES:
        found = [p for p in files if p.suffix.lower() == suffix]
        if found:
            extra = [f"several {suffix} files; using {found[0].name}"] if len(found) > 1 else []
            return found[0], extra
    raise SongLoadError(f"{folder}: no .ssc or .sm file")


def _build_song(folder: Path, path: Path, sim: Simfile, warnings: list[str]) -> Song:
    """Charts first (they can reject the song), then metadata and the audio file."""
    charts: list[Chart] = []

    @functools.cache
    def song_timing() -> TimingMap:  # built once, and only if some chart uses the song's timing
        return _timing_map(sim, "")

    steps = [c for c in sim.charts if (c.stepstype or "").strip().lower() == "dance-single"]
    if not steps:
        raise _Problem(f"no dance-single charts (found {len(sim.charts)} chart(s) of other types)")
    notes = sum((c.notes or "").count(char) for c in steps for char in _NOTE_CHARS)
    if notes > MAX_NOTES:
        raise _Problem(f"{notes:,} notes in the dance-single charts; the limit is {MAX_NOTES:,} "
                       "(real charts have a few thousand)")
    for chart in steps:
        built = _build_chart(sim, chart, song_timing, warnings)
        if built is not None:
            charts.append(built)
    if not charts:
        raise _Problem("no dance-single chart has any notes")
    charts.sort(key=lambda c: (DIFFICULTIES.index(c.difficulty), c.meter, c.description))

    music_path = _resolve_music(folder, (sim.music or "").strip(), warnings)
    length = max((float(c.notes.end_time.max()) for c in charts), default=0.0)
    if music_path is not None:
        try:
            length = max(length, float(soundfile.info(native_path(music_path)).duration))
        except (RuntimeError, OSError, ValueError) as exc:
            warnings.append(f"cannot read the length of {music_path.name} ({cut(str(exc), 120)})")
    stage = (sim.get("CAM2DANCESTAGE") or "").strip() or None
    return Song(
        title=(sim.title or "").strip() or folder.name,
        artist=(sim.artist or "").strip(),
        folder=folder,
        simfile_path=path,
        music_path=music_path,
        bpm_range=_bpm_range(sim.displaybpm, charts),
        length_s=length,
        sample_start=_number(sim.samplestart, 0.0, "#SAMPLESTART", warnings),
        sample_length=_number(sim.samplelength, DEFAULT_SAMPLE_LENGTH, "#SAMPLELENGTH", warnings),
        stage=stage,
        charts=tuple(charts),
        warnings=tuple(warnings),
    )


def _build_chart(sim: Simfile, chart: SimfileChart, song_timing: Callable[[], TimingMap],
                 warnings: list[str]) -> Chart | None:
    """One dance-single chart, or None (with a warning) when it has no notes."""
    difficulty = _difficulty(chart.difficulty)
    description = (chart.description or chart.get("CHARTNAME") or "").strip()
    label = f"{difficulty} chart" + (f" {quoted(description)}" if description else "")
    notes_text = chart.notes or ""
    if not notes_text.strip():
        warnings.append(f"{label} has no note data; skipped")
        return None
    problem = _row_problem(notes_text)
    if problem:
        raise _Problem(f"{label}: {problem}")

    owner = _timing_owner(sim, chart)
    if owner is chart and (chart.get("BPMS") or "").strip():
        timing = _timing_map(chart, f"{label}: ")
    else:
        if owner is chart:
            warnings.append(f"{label} has its own timing but no #BPMS; using the song's timing")
            owner = sim
        timing = song_timing()
    unsupported = [f"{tag} ignored" for tag in ("SPEEDS", "SCROLLS") if _changes(owner.get(tag))]
    if (owner.get("ATTACKS") or chart.get("ATTACKS") or "").strip():
        unsupported.append("ATTACKS ignored")
    fakes = _fake_ranges(owner.get("FAKES"), "" if owner is sim else f"{label}: ")
    try:
        track, dropped = _note_track(notes_text, timing, fakes)
    except (ValueError, IndexError) as exc:  # rows were checked; this is a last guard
        raise _Problem(f"{label}: cannot read note data ({cut(str(exc), 120)})") from None
    if len(track) == 0:
        warnings.append(f"{label} has no notes; skipped")
        return None
    _check_note_times(track, label)
    if not track.mask(*_HITTABLE).any():
        warnings.append(f"{label} has nothing to hit (every note is in a warp or a fake segment); skipped")
        return None
    unsupported += [f"{what} x{count}" for what, count in sorted(dropped.items())]
    return Chart(difficulty=difficulty, meter=_meter(chart.meter), description=description,
                 notes=track, timing=timing, unsupported=tuple(unsupported))


def _row_problem(notes: str) -> str | None:
    """Why the note data is malformed (a cut-off row, a stray character), or None."""
    for m, measure in enumerate(re.split("[,&]", notes)):
        for line in measure.splitlines():
            row = line.strip()
            if not row:
                continue
            if "[" in row:
                row = _KEYSOUND.sub("", row)
            if len(row) != PANELS:
                return (f"truncated note data: row {quoted(row)} in measure {m + 1} has {len(row):,} "
                        f"columns, expected {PANELS}")
            bad = set(row) - _ROW_CHARS
            if bad:
                return f"unknown note {min(bad)!r} in measure {m + 1}"
    return None


def _timing_owner(sim: Simfile, chart: SimfileChart) -> Simfile | SimfileChart:
    """The chart for .ssc v0.7+ charts with any timing tag (split timing), else the simfile."""
    if not isinstance(sim, SSCSimfile):
        return sim
    version = soft_number(sim.version or "0") or 0.0
    if version >= 0.7 and any((chart.get(key) or "").strip() for key in _CHART_TIMING_KEYS):
        return chart
    return sim


def _timing_map(owner: Simfile | SimfileChart, where: str) -> TimingMap:
    """The TimingMap of a chart (``where`` names it) or the song, each number checked where it is read.

    As ``simfile.timing.TimingData`` reads them (the same tags, beats rounded to the tick), but through
    ``game.chart.fields``: no Fraction of the text, and one line naming the tag for a bad number."""
    try:
        bpms = beat_values(owner.bpms, "BPMS", (-MAX_BPM, MAX_BPM), "BPM")
        stops = beat_values(owner.stops, "STOPS", (-MAX_SECONDS, MAX_SECONDS), "length in seconds")
        delays = beat_values(owner.delays, "DELAYS", (-MAX_SECONDS, MAX_SECONDS), "length in seconds")
        warps = beat_values(owner.get("WARPS"), "WARPS", (-MAX_BEAT, MAX_BEAT), "length in beats",
                            tick_values=True)
        offset = tag_number(owner.offset, "OFFSET", -MAX_SECONDS, MAX_SECONDS)
    except FieldError as exc:
        raise _Problem(f"{where}{exc}") from None
    if not bpms:
        raise _Problem(f"{where}no #BPMS")
    try:
        return TimingMap(offset, bpms, stops, delays, warps)
    except ValueError as exc:
        raise _Problem(f"{where}bad timing: {exc}") from None


def _check_note_times(track: NoteTrack, label: str) -> None:
    """Refuse a chart whose notes come more than a day from the start (a BPM of 0.0001, say)."""
    far = np.maximum(np.abs(track.time), np.abs(track.end_time)) > MAX_SECONDS
    if far.any():
        i = int(np.argmax(far))
        raise _Problem(f"{label}: the note at beat {track.beat[i]:g} comes at {track.time[i]:.3g} s, more than a "
                       f"day ({MAX_SECONDS:,.0f} s) into the song, which makes no musical sense")


def _note_track(notes_text: str, timing: TimingMap, fakes: list[tuple[float, float]]
                ) -> tuple[NoteTrack, Counter[str]]:
    """Notes -> NoteTrack with one vectorised beat->seconds conversion; counts what was dropped."""
    beat: list[float] = []
    end: list[float] = []
    panel: list[int] = []
    kind: list[int] = []
    dropped: Counter[str] = Counter()
    grouped = group_notes(NoteData(notes_text), join_heads_to_tails=True,
                          orphaned_head=OrphanedNotes.KEEP_ORPHAN, orphaned_tail=OrphanedNotes.KEEP_ORPHAN)
    for note in (n for group in grouped for n in group):
        if note.player != 0:
            dropped["second-player note"] += 1
            continue
        note_kind = _KINDS.get(note.note_type)
        tail = note.beat
        if isinstance(note, NoteWithTail):
            tail = note.tail_beat
        elif note.note_type in (NoteType.HOLD_HEAD, NoteType.ROLL_HEAD):
            dropped["hold head without tail (played as tap)"] += 1
            note_kind = NoteKind.TAP
        elif note.note_type is NoteType.TAIL:
            dropped["hold tail without head"] += 1
            continue
        if note_kind is None:  # keysounds, attacks
            dropped[note.note_type.name.lower()] += 1
            continue
        beat.append(float(note.beat))
        end.append(float(tail))
        panel.append(note.column)
        kind.append(int(note_kind))
    n = len(beat)
    beats = np.array(beat + end, dtype=np.float64)
    times = np.asarray(timing.seconds_at(beats))
    kinds = np.array(kind, dtype=np.int8)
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
    panel_a, kinds = np.array(panel, dtype=np.int8)[keep], kinds[keep]
    order = np.lexsort((panel_a, beat_a, time))
    rows = np.unique(beat_a[order], return_inverse=True)[1].astype(np.int32)
    track = NoteTrack(time[order], beat_a[order], end_time[order], end_beat[order], panel_a[order],
                      kinds[order], rows)
    return track, dropped


def _fake_ranges(text: str | None, where: str) -> list[tuple[float, float]]:
    """#FAKES as (start beat, length) pairs; lengths <= 0 are ignored (as StepMania does)."""
    try:
        pairs = beat_values(text, "FAKES", (-MAX_BEAT, MAX_BEAT), "length in beats")
    except FieldError as exc:
        raise _Problem(f"{where}{exc}") from None
    return [(beat, length) for beat, length in pairs if length > 0]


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


def _resolve_music(folder: Path, name: str, warnings: list[str]) -> Path | None:
    """#MUSIC (matched case-insensitively, as on Windows), else the folder's only audio file; never outside.

    The warning that says why there is no music starts with "audio file" (see :func:`music_warning`)."""
    try:
        listing = sorted(p for p in folder.iterdir() if _song_file(folder, p.name) is not None)
    except OSError:
        listing = []
    why = "not found"
    if name:
        try:
            inside(folder, name, "the song folder")
        except PathRefused as refused:
            why = str(refused)
        else:
            exact = _song_file(folder, name)
            if exact is not None:
                return exact
            wanted = name.replace("\\", "/").rsplit("/", 1)[-1].lower()
            for p in listing:
                if p.name.lower() == wanted:
                    return p
    audio = [p for p in listing if p.suffix.lower() in AUDIO_SUFFIXES and not p.name.startswith(".")]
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
