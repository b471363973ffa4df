"""Song descriptions and the composer: tempo map, sections and patterns become exact musical events.

A song is plain data (:class:`SongSpec`). :func:`compose` turns it into a :class:`Composition`:
every note with its beat (an exact ``Fraction``) and its time in seconds, computed exactly
from the tempo map (BPM changes and stops, StepMania's semantics). The synthesizer renders
those same events, so the bundled songs double as test data whose every onset is known.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from game.audio.synth import PITCHED_VOICES, SAMPLE_RATE, Tone, render

__all__ = [
    "SONGS", "Composition", "DrumPattern", "MusicEvent", "Section", "SongSpec", "TempoMap",
    "beat_times", "compose", "render_composition", "song_spec",
]

BEATS_PER_BAR = 4
STEPS_PER_BAR = 16  # patterns are written on a 16th-note grid
STEP = Fraction(BEATS_PER_BAR, STEPS_PER_BAR)
STOP_RING_S = 0.12  # sounds struck at (or ringing into) a stop are choked this long after it starts
STAB_S = 0.12  # a pitched note of no length (struck on a stop) sounds this long
TAIL_S = 1.5  # audio after the last beat, for the final chord to ring out
MAJOR = (0, 2, 4, 5, 7, 9, 11)
MINOR = (0, 2, 3, 5, 7, 8, 10)
LEAD_RANGE = (-3, 8)  # lead melody range, in scale degrees around the tonic of octave 5
FILL = "....x...x.x.xxxx"  # snare roll replacing the last bar's snare in sections with a fill


def _millis_exact(value: Fraction, what: str) -> None:
    """The .ssc stores timing with 3 decimals; anything finer would make the chart disagree with the audio."""
    if (value * 1000).denominator != 1:
        raise ValueError(f"{what} {value} is not a whole number of milliseconds/millibeats")


@dataclass(frozen=True)
class TempoMap:
    """BPM changes ``(beat, bpm)`` and stops ``(beat, seconds)``; beat 0 sounds at ``lead_in`` seconds.

    A stop at beat B freezes the beat for its duration *after* B is reached, as in StepMania:
    a note on B is hit when the stop starts. The .ssc ``#OFFSET`` is ``-lead_in``.
    """

    bpms: tuple[tuple[Fraction, Fraction], ...]
    stops: tuple[tuple[Fraction, Fraction], ...] = ()
    lead_in: Fraction = Fraction(0)

    def __post_init__(self) -> None:
        if not self.bpms or self.bpms[0][0] != 0:
            raise ValueError("the first BPM must start at beat 0")
        for events in (self.bpms, self.stops):
            beats = [b for b, _ in events]
            if beats != sorted(set(beats)):
                raise ValueError(f"timing events must be on increasing beats: {beats}")
        for beat, value in self.bpms + self.stops:
            _millis_exact(beat, "beat")
            _millis_exact(value, "BPM/stop")
            if value <= 0:
                raise ValueError(f"BPMs and stops must be positive, got {value} at beat {beat}")
        _millis_exact(self.lead_in, "lead-in")

    def seconds_at(self, beat: Fraction) -> Fraction:
        """Exact song time of ``beat`` (at a stop's beat: when the stop starts)."""
        t = self.lead_in + sum((sec for b, sec in self.stops if b < beat), Fraction(0))
        for i, (b0, bpm) in enumerate(self.bpms):
            b1 = self.bpms[i + 1][0] if i + 1 < len(self.bpms) else None
            hi = beat if b1 is None else min(beat, b1)
            if i > 0 and hi <= b0:
                break
            t += (hi - b0) * 60 / bpm
        return t

    def time_at(self, beat: Fraction) -> float:
        """Song time of ``beat`` in seconds, as float64."""
        return float(self.seconds_at(beat))

    def stop_at_or_after(self, beat: Fraction) -> Fraction | None:
        """The beat of the first stop at or after ``beat``, if any."""
        return next((b for b, _ in self.stops if b >= beat), None)


@dataclass(frozen=True)
class DrumPattern:
    """One bar of drums on the 16th grid: ``x`` a hit, ``o`` a ghost (soft) hit, ``.`` silence."""

    kick: str
    snare: str = "." * STEPS_PER_BAR
    hat: str = "." * STEPS_PER_BAR
    open_hat: str = "." * STEPS_PER_BAR

    def __post_init__(self) -> None:
        for name in ("kick", "snare", "hat", "open_hat"):
            if len(getattr(self, name)) != STEPS_PER_BAR:
                raise ValueError(f"drum pattern {name} must have {STEPS_PER_BAR} steps")


@dataclass(frozen=True)
class Section:
    """A run of bars sharing patterns. ``chords`` are scale degrees (0 = tonic), one a bar, cycled.

    ``bass`` is a 16-step bar: ``R`` root, ``3`` third, ``5`` fifth, ``O`` octave, ``-`` holds the
    previous note, ``.`` rest. Sections of the same name get the same melody (a chorus repeats).
    """

    name: str
    bars: int
    chords: tuple[int, ...]
    drums: DrumPattern | None
    bass: str | None
    lead: bool = False
    pad: bool = True
    fill: bool = False

    def __post_init__(self) -> None:
        if self.bars <= 0 or not self.chords:
            raise ValueError(f"section {self.name!r} needs bars and chords")
        if self.lead and self.bars % 4:
            raise ValueError(f"section {self.name!r}: melodies come in 4-bar phrases, got {self.bars} bars")
        if self.bass is not None and len(self.bass) != STEPS_PER_BAR:
            raise ValueError(f"section {self.name!r}: bass pattern must have {STEPS_PER_BAR} steps")


@dataclass(frozen=True)
class SongSpec:
    """Everything needed to compose, render and chart one bundled song."""

    folder: str  # song folder name and file stem
    title: str
    genre: str
    seed: int
    tempo: TempoMap
    tonic: int  # MIDI note of the key's tonic (around octave 3)
    scale: tuple[int, ...]
    sections: tuple[Section, ...]
    preview: str  # name of the section where the song-select preview starts

    def __post_init__(self) -> None:
        if len(self.scale) != 7:
            raise ValueError(f"song {self.folder!r}: a scale has 7 degrees, got {self.scale}")
        if self.preview not in {s.name for s in self.sections}:
            raise ValueError(f"song {self.folder!r}: preview section {self.preview!r} does not exist")

    def degree_pitch(self, degree: int) -> int:
        """MIDI pitch of a scale degree counted from the tonic (7 = the tonic an octave up)."""
        return self.tonic + 12 * (degree // 7) + self.scale[degree % 7]


@dataclass(frozen=True)
class MusicEvent:
    """One note: ``part`` is a synth voice; ``length`` in beats (0 for drums); times in seconds."""

    part: str
    beat: Fraction
    length: Fraction
    time: float
    end_time: float
    pitch: int = 0
    velocity: float = 1.0

    @property
    def end_beat(self) -> Fraction:
        return self.beat + self.length


@dataclass(frozen=True)
class Composition:
    """A composed song: its spec, its events sorted by (beat, part, pitch), and its length."""

    spec: SongSpec
    events: tuple[MusicEvent, ...]
    total_beats: int
    length_s: float
    section_starts: tuple[tuple[str, Fraction], ...]  # (section name, first beat)

    def tones(self) -> list[Tone]:
        """The synth tones of every event; sounds reaching a stop are cut when it silences the music."""
        tempo = self.spec.tempo
        tones = []
        for e in self.events:
            stop = tempo.stop_at_or_after(e.beat)
            cut = None if stop is None else tempo.time_at(stop) + STOP_RING_S
            duration = max(e.end_time - e.time, STAB_S) if e.part in PITCHED_VOICES else 0.0
            tones.append(Tone(e.part, e.time, duration, float(e.pitch), e.velocity, cut))
        return tones


def _notes_of(pattern: str) -> list[tuple[int, int, str]]:
    """Parse a step pattern into ``(step, length in steps, symbol)``; ``-`` extends, ``.`` rests."""
    notes: list[tuple[int, int, str]] = []
    for i, ch in enumerate(pattern):
        if ch == "-" and notes and notes[-1][0] + notes[-1][1] == i:
            notes[-1] = (notes[-1][0], notes[-1][1] + 1, notes[-1][2])
        elif ch not in ".-":
            notes.append((i, 1, ch))
    return notes


def _fold(pitch: int, low: int) -> int:
    """Move ``pitch`` by octaves into [low, low + 12)."""
    return low + (pitch - low) % 12


def _bass_pitch(spec: SongSpec, chord: int, symbol: str) -> int:
    root = _fold(spec.degree_pitch(chord), 33)  # A1..G#2
    offset = {"R": 0, "O": 12, "3": spec.degree_pitch(chord + 2) - spec.degree_pitch(chord),
              "5": spec.degree_pitch(chord + 4) - spec.degree_pitch(chord)}
    if symbol not in offset:
        raise ValueError(f"unknown bass symbol {symbol!r} in song {spec.folder}")
    return root + offset[symbol]


# Two-bar lead rhythms (x onset, - held, . rest), all onsets on the 8th grid so charts can use them.
OPENINGS = (
    "x---x-x-x---x-x-" "x---x---x-x-x---",
    "x-x-x---x---x-x-" "x-x-x---x-------",
    "x---x---x-x---x-" "x---x---x---x-x-",
    "..x-x-x-x---x-x-" "x-x-x-x-x---x---",
)
CLOSINGS = (
    "x-x-x---x---x-x-" "x---------------",
    "x---x-x-x---x---" "x-------x-------",
    "x-x-x-x-x---x---" "x-----------....",
    "x---x---x-x-x-x-" "x-------------..",
)


def _walk(rhythm: str, chords: list[int], prev: int, rng: np.random.Generator,
          land_on_root: bool) -> list[tuple[int, int, int]]:
    """Pitches for a rhythm: chord tones on the beat, scale steps between; ``(step, steps, degree)``."""
    lo, hi = LEAD_RANGE
    notes = _notes_of(rhythm)
    out = []
    for i, (step, length, _) in enumerate(notes):
        chord = chords[step // STEPS_PER_BAR]
        last = i == len(notes) - 1
        if step % 4 == 0 or last:
            wanted = (0,) if last and land_on_root else (0, 2, 4)
            tones = sorted((d for d in range(lo, hi + 1) if (d - chord) % 7 in wanted),
                           key=lambda d: (abs(d - prev), d))
            pick = tones[0] if last or len(tones) == 1 or rng.random() < 0.6 else tones[1]
        else:
            toward_middle = 1 if prev < (lo + hi) / 2 else -1
            pick = int(np.clip(prev + (toward_middle if rng.random() < 0.6 else -toward_middle), lo, hi))
        out.append((step, length, pick))
        prev = pick
    return out


def _lead_line(spec: SongSpec, sec: Section) -> list[tuple[int, int, int]]:
    """A melody for a section as ``(step from section start, steps, degree)``.

    Four-bar phrases: a two-bar opening, fixed for the section, then a varied two-bar closing;
    the last closing lands on the chord root. Seeded by the section's name, so repeats repeat.
    """
    rng = np.random.default_rng([spec.seed, zlib.crc32(sec.name.encode())])
    chords = [sec.chords[k % len(sec.chords)] for k in range(sec.bars)]
    opening_rhythm = OPENINGS[rng.integers(len(OPENINGS))]
    opening = _walk(opening_rhythm, chords[:2], 2, rng, False)
    line = []
    for bar in range(0, sec.bars, 4):
        line += [(bar * STEPS_PER_BAR + s, n, d) for s, n, d in opening]
        if bar + 2 < sec.bars:
            closing = _walk(CLOSINGS[rng.integers(len(CLOSINGS))], chords[bar + 2: bar + 4],
                            opening[-1][2], rng, bar + 4 >= sec.bars)
            line += [((bar + 2) * STEPS_PER_BAR + s, n, d) for s, n, d in closing]
    return line


_Raw = tuple[str, Fraction, Fraction, int, float]  # part, beat, length, pitch, velocity


def _section_notes(spec: SongSpec, sec: Section, first_bar: int) -> list[_Raw]:
    """The raw notes ``(part, beat, length, pitch, velocity)`` of one section."""
    raw = []
    bar_beat = [Fraction(BEATS_PER_BAR * (first_bar + k)) for k in range(sec.bars)]
    for k in range(sec.bars):
        b0, chord = bar_beat[k], sec.chords[k % len(sec.chords)]
        if sec.drums is not None:
            if k == 0:
                raw.append(("crash", b0, Fraction(0), 0, 1.0))
            snare = FILL if sec.fill and k == sec.bars - 1 else sec.drums.snare
            for part, pattern in (("kick", sec.drums.kick), ("snare", snare), ("hat", sec.drums.hat),
                                  ("open_hat", sec.drums.open_hat)):
                raw += [(part, b0 + s * STEP, Fraction(0), 0, 1.0 if sym == "x" else 0.5)
                        for s, _, sym in _notes_of(pattern)]
        if sec.bass is not None:
            raw += [("bass", b0 + s * STEP, n * STEP, _bass_pitch(spec, chord, sym), 1.0)
                    for s, n, sym in _notes_of(sec.bass)]
        if sec.pad:
            raw += [("pad", b0, Fraction(BEATS_PER_BAR), _fold(spec.degree_pitch(chord + d), 53), 0.8)
                    for d in (0, 2, 4)]
    if sec.lead:
        lead_base = _fold(spec.tonic, 60) + 12 - spec.tonic  # degree 0 = the tonic in octave 5
        raw += [("lead", bar_beat[0] + s * STEP, n * STEP, spec.degree_pitch(d) + lead_base, 0.9)
                for s, n, d in _lead_line(spec, sec)]
    return raw


def compose(spec: SongSpec) -> Composition:
    """Compose a song: every event at its exact beat and time; notes are cut short by stops."""
    raw = []
    starts = []
    bar = 0
    for sec in spec.sections:
        starts.append((sec.name, Fraction(BEATS_PER_BAR * bar)))
        raw += _section_notes(spec, sec, bar)
        bar += sec.bars
    tempo = spec.tempo
    for stop, _ in tempo.stops:
        # The music really pauses: a cymbal choke on the stop, and nothing sustains through it
        # (notes struck on the stop become stabs, notes held across it end there).
        if not any(p == "crash" and b == stop for p, b, *_ in raw):
            raw.append(("crash", stop, Fraction(0), 0, 1.0))
        raw = [(p, b, Fraction(0) if b == stop else stop - b if b < stop < b + n else n, m, v)
               for p, b, n, m, v in raw]
    raw.sort(key=lambda r: (r[1], r[0], r[3]))
    events = tuple(MusicEvent(p, b, n, tempo.time_at(b), tempo.time_at(b + n), m, v) for p, b, n, m, v in raw)
    total = BEATS_PER_BAR * bar
    return Composition(spec, events, total, tempo.time_at(Fraction(total)) + TAIL_S, tuple(starts))


def render_composition(composition: Composition, sr: int = SAMPLE_RATE) -> np.ndarray:
    """The song's audio: mono float32 at ``sr``, peak-normalised."""
    return render(composition.tones(), composition.length_s, composition.spec.seed, sr)


def beat_times(spec: SongSpec) -> np.ndarray:
    """Exact time in seconds of every whole beat of the song, index = beat number (float64)."""
    total = sum(s.bars for s in spec.sections) * BEATS_PER_BAR
    return np.array([spec.tempo.time_at(Fraction(b)) for b in range(total + 1)], dtype=np.float64)


def song_spec(folder: str) -> SongSpec:
    """The bundled song description with this folder name."""
    for spec in SONGS:
        if spec.folder == folder:
            return spec
    raise KeyError(f"no bundled song {folder!r}; known: {[s.folder for s in SONGS]}")


# --- the bundled songs -------------------------------------------------------------------------
F = Fraction
_HATS8 = "x.x.x.x.x.x.x.x."
_FOUR = DrumPattern("x...x...x...x...", "....x.......x...", "x...x...x...x...", "..x...x...x...x.")
_FOUR_INTRO = DrumPattern("x...x...x...x...", hat=_HATS8)
_BREAK = DrumPattern("x...............", hat="..x...x...x...x.")
_END = DrumPattern("x...............")
_HOLD = "R---------------"

NEON_ARCADE = SongSpec(
    "NeonArcade", "Neon Arcade", "Electro-pop", 128,
    TempoMap(((F(0), F(128)),), lead_in=F(1, 4)), 48, MAJOR,
    (
        Section("intro", 2, (5, 3), _FOUR_INTRO, None),
        Section("verse", 8, (5, 3, 0, 4), _FOUR, "R-.R..R-R-.R..5-", lead=True),
        Section("build", 4, (3, 4, 3, 4), _FOUR, "R-R-R-R-R-R-R-R-", fill=True),
        Section("chorus", 8, (3, 0, 4, 5), _FOUR, "R-R-O-R-R-R-O-5-", lead=True),
        Section("break", 4, (5, 3, 0, 4), _BREAK, _HOLD, fill=True),
        Section("verse", 8, (5, 3, 0, 4), _FOUR, "R-.R..R-R-.R..5-", lead=True),
        Section("chorus", 8, (3, 0, 4, 5), _FOUR, "R-R-O-R-R-R-O-5-", lead=True),
        Section("outro", 2, (0, 0), _END, _HOLD),
    ),
    preview="chorus",
)

_DNB_A = DrumPattern("x.........x.....", "....x..o.o..x...", _HATS8)
_DNB_B = DrumPattern("x.x.......x.....", "....x..o.o..x..o", "x.xxx.x.x.xxx.x.", "..............x.")
_DNB_INTRO = DrumPattern("x...............", hat=_HATS8)

NIGHT_CIRCUIT = SongSpec(
    "NightCircuit", "Night Circuit", "Drum and bass", 150,
    TempoMap(((F(0), F(150)),), lead_in=F(1, 5)), 50, MINOR,
    (
        Section("intro", 2, (0, 5), _DNB_INTRO, None),
        Section("a", 8, (0, 5, 2, 6), _DNB_A, "R-----R-R-------", lead=True),
        Section("b", 8, (5, 6, 0, 0), _DNB_B, "R-------5-----R-", lead=True, fill=True),
        Section("break", 4, (0, 5, 2, 6), _BREAK, _HOLD, fill=True),
        Section("a", 8, (0, 5, 2, 6), _DNB_A, "R-----R-R-------", lead=True),
        Section("b", 8, (5, 6, 0, 0), _DNB_B, "R-------5-----R-", lead=True, fill=True),
        Section("drop", 8, (0, 5, 2, 6), _DNB_B, "R-R---O-R-R-5-3-"),
        Section("outro", 2, (0, 0), _END, _HOLD),
    ),
    preview="b",
)

_ROCK = DrumPattern("x.....x...x.....", "....x.......x...", _HATS8)
_ROCK_INTRO = DrumPattern("x.....x...x.....", hat=_HATS8)

GEAR_SHIFT = SongSpec(
    "GearShift", "Gear Shift", "Synth rock", 160,
    # 120 BPM for 18 bars, then 160; a one-beat stop before each of the two big entries.
    TempoMap(((F(0), F(120)), (F(72), F(160))), ((F(70), F(1, 2)), (F(118), F(3, 8))), lead_in=F(3, 10)),
    52, MINOR,
    (
        Section("intro", 2, (0, 5), _ROCK_INTRO, None),
        Section("verse", 8, (0, 5, 3, 6), _ROCK, "R--R--R-R-.R.5-.", lead=True),
        Section("build", 8, (3, 4, 3, 4), _ROCK, "R-R-R-R-R-R-R-R-", fill=True),
        Section("chorus", 8, (5, 6, 0, 0), _FOUR, "R-R-R-R-O-R-5-R-", lead=True),
        Section("break", 4, (0, 5, 3, 6), _BREAK, _HOLD, fill=True),
        Section("chorus", 8, (5, 6, 0, 0), _FOUR, "R-R-R-R-O-R-5-R-", lead=True),
        Section("verse", 8, (0, 5, 3, 6), _FOUR, "R--R--R-R-.R.5-.", lead=True),
        Section("outro", 2, (0, 0), _END, _HOLD),
    ),
    preview="chorus",
)

SONGS: tuple[SongSpec, ...] = (NEON_ARCADE, NIGHT_CIRCUIT, GEAR_SHIFT)
