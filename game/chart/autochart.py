"""Step charts for any music: rows from measured onsets on the beat grid, panels from a foot model.

Every 16th-note slot of the grid is measured (attack strength, normalised to the song's beats;
whether the sound sustains). Each level adds rows to the level below it (so density only rises),
strongest slots first, each at least ``min_gap`` slots from its neighbours; a slot needs the strength
its kind asks for (quarter, eighth or sixteenth: ``thresholds``), and runs of rows at 16th or 8th
spacing are capped (``max_runs``). So the levels differ in rhythm, not just density:

- Beginner: strong beats at most every other beat, no jumps, holds on sustained sounds;
- Easy: quarter notes, no jumps, holds;
- Medium: quarters with short 8th-note figures (up to three in a row), jumps on the strongest accents;
- Hard: 8th-note streams, more jumps, occasional crossovers;
- Challenge: 16ths where the music has them (an attack on the 16th slot that stands out of the song's
  16th slots: ``SIXTEENTH_CONTRAST``), crossovers and candles.

A chart's meter comes from its notes per second within its level's range (``meter``, ``nps``), each
level at least one above the one below: five distinct meters from 1 to 12.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from game.audio.beats import BeatGrid
from game.audio.decode import Audio
from game.audio.onsets import attack_times
from game.chart.autochart_feet import FeetRules, FootModel
from game.chart.notes import NoteKind
from game.messages import quoted

__all__ = ["LEVELS", "MAX_METER", "AutoChart", "AutoNote", "Level", "SlotFeatures", "generate_charts",
           "measure_slots"]

SLOTS_PER_BEAT = 4
SUSTAIN_RATIO = 0.55  # a sound whose tonal level stays above this share of its attack level sustains
NEVER = float("inf")
SIXTEENTH_CONTRAST = 3.0  # a 16th slot also needs this many times the song's median 16th-slot strength
MAX_METER = 12


@dataclass(frozen=True)
class Level:
    """What one difficulty may use."""

    name: str
    thresholds: tuple[float, float, float]  # strength a quarter, eighth and sixteenth slot needs (NEVER: none)
    min_gap: int  # slots between rows, at least
    max_runs: tuple[int, int]  # most rows in a row at 16th and at 8th spacing
    exclusive_holds: bool  # no steps while a hold is down
    hold_gap: int  # slots from one hold's end to the next hold's start, at least
    jump_quantile: float  # the strongest accents on beats above this quantile become jumps (1: none)
    feet: FeetRules
    meter: tuple[int, int]
    nps: tuple[float, float]  # notes per second mapped onto the meter range


LEVELS = (
    Level("Beginner", (0.8, NEVER, NEVER), 8, (1, 1), True, 32, 1.0, FeetRules(), (1, 2), (0.4, 1.2)),
    Level("Easy", (0.45, NEVER, NEVER), 4, (1, 1), True, 32, 1.0, FeetRules(), (3, 4), (1.0, 2.2)),
    Level("Medium", (0.3, 0.5, NEVER), 2, (1, 3), False, 16, 0.985, FeetRules(), (5, 7), (1.8, 3.4)),
    Level("Hard", (0.2, 0.3, NEVER), 2, (1, 16), False, 16, 0.95, FeetRules(crossover=0.08), (8, 10), (3.0, 5.0)),
    Level("Challenge", (0.15, 0.25, 0.2), 1, (6, 64), False, 16, 0.93, FeetRules(crossover=0.12, candle=0.6),
          (10, 12), (4.0, 7.0)),
)


@dataclass(frozen=True)
class SlotFeatures:
    """Per 16th slot from the first to the last music beat: its beat, time, strength and sustain."""

    beat: np.ndarray  # chart beat (float, multiples of 1/4)
    time: np.ndarray
    strength: np.ndarray  # attack strength / median strength of the song's beats
    sustain: np.ndarray  # beats the sound holds after the slot (0: it does not)


@dataclass(frozen=True)
class AutoNote:
    """A chart note: ``end_beat > beat`` for holds."""

    beat: Fraction
    panel: int
    kind: NoteKind
    end_beat: Fraction


@dataclass(frozen=True)
class AutoChart:
    """A generated dance-single chart."""

    difficulty: str
    meter: int
    notes: tuple[AutoNote, ...]
    nps: float


def measure_slots(audio: Audio, grid: BeatGrid) -> SlotFeatures:
    """Measure every 16th slot of the grid's music beats."""
    x, sr = audio.samples, audio.sr
    first, last = int(grid.beat_numbers.min()), int(grid.beat_numbers.max())
    beat = first + np.arange((last - first) * SLOTS_PER_BEAT + 1) / SLOTS_PER_BEAT
    time = grid.time_of(beat)
    period = float(np.median(np.diff(grid.beats))) if grid.beats.shape[0] > 1 else 0.5
    window = min(0.012, period / SLOTS_PER_BEAT / 3)
    found = attack_times(x, sr, time, before=window, after=window)
    on_beat = found.strength[::SLOTS_PER_BEAT]
    ref = float(np.median(on_beat[on_beat > 0])) if np.any(on_beat > 0) else 1.0
    strength = np.where(np.abs(found.times - time) < window * 0.9, found.strength / ref, 0.0)
    return SlotFeatures(beat, time, strength, _sustain(x, sr, time, period))


def _sustain(x: np.ndarray, sr: int, time: np.ndarray, period: float) -> np.ndarray:
    """Beats (up to 4, in halves) for which the 150-1500 Hz level stays near its level after each slot."""
    from scipy import signal

    hop = max(1, int(0.01 * sr))
    sos = signal.butter(2, (150.0, 1500.0), btype="band", fs=sr, output="sos")
    n = x.shape[0] // hop
    band = signal.sosfilt(sos, x[: n * hop].astype(np.float64)).reshape(n, hop)
    level = np.sqrt(np.mean(band * band, axis=1))
    frames = np.clip((time / 0.01).astype(np.int64), 0, max(n - 1, 0))
    start = level[np.clip(frames + max(1, int(0.05 / 0.01)), 0, n - 1)]
    out = np.zeros(time.shape[0])
    for halves in range(1, 9):
        probe = level[np.clip(frames + int(halves * 0.5 * period / 0.01), 0, n - 1)]
        holding = (probe >= SUSTAIN_RATIO * start) & (out == (halves - 1) * 0.5)
        out[holding] = halves * 0.5
    return np.where(start > 0.02 * float(level.max() or 1.0), out, 0.0)


def _slot_kind(i: int) -> int:
    """0 for a quarter-note slot, 1 for an eighth, 2 for a sixteenth."""
    return 0 if i % SLOTS_PER_BEAT == 0 else 1 if i % 2 == 0 else 2


def _run(taken: np.ndarray, i: int, step: int) -> int:
    """Rows in a row at ``step`` slots' spacing through slot ``i`` if ``i`` were taken."""
    n = 1
    for direction in (-1, 1):
        j = i + direction * step
        while 0 <= j < taken.shape[0] and taken[j]:
            n += 1
            j += direction * step
    return n


def _rows(slots: SlotFeatures, level: Level, base: set[int]) -> set[int]:
    """Slot indices with a row: ``base`` (the level below) plus the strongest allowed candidates."""
    rows = set(base)
    n = slots.beat.shape[0]
    taken = np.zeros(n, dtype=bool)
    taken[list(rows)] = True
    odd = slots.strength[1::2]
    thresholds = (*level.thresholds[:2],
                  max(level.thresholds[2], SIXTEENTH_CONTRAST * float(np.median(odd)) if odd.size else NEVER))
    order = np.argsort(-slots.strength, kind="stable")
    for i in order.tolist():
        if taken[i] or slots.strength[i] < thresholds[_slot_kind(i)]:
            continue
        lo, hi = max(0, i - level.min_gap + 1), min(n, i + level.min_gap)
        if taken[lo:hi].any():
            continue
        if _run(taken, i, 1) > level.max_runs[0] or _run(taken, i, 2) > level.max_runs[1]:
            continue
        rows.add(i)
        taken[i] = True
    return rows


def _chart(slots: SlotFeatures, level: Level, rows: set[int], seed: int) -> list[AutoNote]:
    """Panels for the rows: jumps on accents, holds on sustains, the rest stepped by the foot model."""
    rng = np.random.default_rng([seed, LEVELS.index(level)])
    feet = FootModel(level.feet, rng)
    ordered = sorted(rows)
    strong = slots.strength[ordered]
    accent = float(np.quantile(strong, level.jump_quantile)) if ordered and level.jump_quantile < 1 else np.inf
    notes: list[AutoNote] = []
    hold_end = -1  # slot where the current hold ends
    last_hold = -level.hold_gap  # slot where the last hold ended
    for n, i in enumerate(ordered):
        beat = Fraction(int(round(slots.beat[i] * SLOTS_PER_BEAT)), SLOTS_PER_BEAT)
        if feet.held is not None and i > hold_end:
            feet.held = None  # the hold is over: both feet are free again
        if feet.held is not None and level.exclusive_holds:
            continue  # nothing else while a hold is down at the low levels
        if feet.held is None and slots.strength[i] >= accent and i % SLOTS_PER_BEAT == 0:
            for panel in feet.jump():
                notes.append(AutoNote(beat, panel, NoteKind.TAP, beat))
            continue
        foot, panel = feet.step()
        length = int(slots.sustain[i] * SLOTS_PER_BEAT)
        end = min(i + length, len(slots.beat) - 1)
        inside = [r for r in ordered[n + 1:n + 1 + length] if r <= end + level.min_gap]
        # A hold: on a beat, two beats or longer; at exclusive levels only over rows weaker than its start.
        weaker_inside = all(slots.strength[r] < slots.strength[i] for r in inside)
        if (feet.held is None and length >= 2 * SLOTS_PER_BEAT and i % SLOTS_PER_BEAT == 0
                and i - last_hold >= level.hold_gap and (not level.exclusive_holds or weaker_inside)):
            end_beat = Fraction(int(round(slots.beat[end] * SLOTS_PER_BEAT)), SLOTS_PER_BEAT)
            notes.append(AutoNote(beat, panel, NoteKind.HOLD, end_beat))
            feet.held, hold_end = foot, end + (level.min_gap - 1 if level.exclusive_holds else 0)
            last_hold = end
        else:
            notes.append(AutoNote(beat, panel, NoteKind.TAP, beat))
    return notes


def _meter(level: Level, nps: float, below: int) -> int:
    """The level's meter for ``nps`` notes a second, at least one above ``below`` and at most ``MAX_METER``."""
    lo, hi = level.meter
    a, b = level.nps
    frac = min(max((nps - a) / (b - a), 0.0), 0.999)
    return min(MAX_METER, max(lo + int(frac * (hi - lo + 1)), below + 1))


def generate_charts(audio: Audio, grid: BeatGrid, difficulties: tuple[str, ...] | None = None,
                    seed: int = 0) -> list[AutoChart]:
    """Charts of the given difficulties (default: all of ``LEVELS``), each denser than the one before."""
    wanted = difficulties or tuple(lv.name for lv in LEVELS)
    unknown = [d for d in wanted if d not in {lv.name for lv in LEVELS}]
    if unknown:
        raise ValueError(f"unknown difficulty {quoted(unknown[0])}; expected some of {[lv.name for lv in LEVELS]}")
    slots = measure_slots(audio, grid)
    charts = []
    rows: set[int] = set()
    meter = 0
    for level in LEVELS:
        rows = _rows(slots, level, rows)
        notes = _chart(slots, level, rows, seed)
        beats = sorted({n.beat for n in notes})
        span = float(grid.time_of(float(beats[-1])) - grid.time_of(float(beats[0]))) if len(beats) > 1 else 0.0
        nps = len(beats) / span if span > 0 else 0.0
        meter = _meter(level, nps, meter)
        if level.name in wanted:
            charts.append(AutoChart(level.name, meter, tuple(sorted(notes, key=lambda n: (n.beat, n.panel))), nps))
    return charts
