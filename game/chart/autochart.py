"""Step charts for any music: rows from measured onsets on the beat grid, panels from a foot model.

Every 16th-note slot of the grid is measured (attack strength, normalised to the song's beats;
whether the sound sustains). Each level adds rows to the level below it (so density only rises):
quarters for Beginner and Easy, eighths for Medium and Hard, sixteenths where the music has them
for Challenge, strongest slots first, each at least ``min_gap`` slots from its neighbours. Holds
follow sustained sounds, jumps the strongest accents at the higher levels.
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

__all__ = ["LEVELS", "AutoChart", "AutoNote", "Level", "SlotFeatures", "generate_charts", "measure_slots"]

SLOTS_PER_BEAT = 4
SUSTAIN_RATIO = 0.55  # a sound whose tonal level stays above this share of its attack level sustains


@dataclass(frozen=True)
class Level:
    """What one difficulty may use."""

    name: str
    grid: int  # rows on multiples of this many slots (4: quarters, 2: eighths, 1: sixteenths)
    threshold: float  # normalised onset strength a row needs
    min_gap: int  # slots between rows, at least
    holds: bool
    exclusive_holds: bool  # no steps while a hold is down
    jump_quantile: float  # the strongest accents above this quantile become jumps (1: none)
    feet: FeetRules
    meter: tuple[int, int]
    nps: tuple[float, float]  # notes per second mapped onto the meter range


LEVELS = (
    Level("Beginner", 4, 0.6, 8, True, True, 1.0, FeetRules(), (1, 2), (0.5, 1.2)),
    Level("Easy", 4, 0.35, 4, True, True, 1.0, FeetRules(), (2, 4), (1.0, 2.2)),
    Level("Medium", 2, 0.9, 2, True, False, 0.985, FeetRules(), (4, 7), (2.0, 3.6)),
    Level("Hard", 2, 0.2, 2, True, False, 0.95, FeetRules(crossover=0.08), (7, 10), (3.0, 5.0)),
    Level("Challenge", 1, 0.25, 1, True, False, 0.93, FeetRules(crossover=0.12, candle=0.6), (9, 13),
          (4.5, 8.0)),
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


def _rows(slots: SlotFeatures, level: Level, base: set[int]) -> set[int]:
    """Slot indices with a row: ``base`` (the level below) plus the strongest allowed candidates."""
    rows = set(base)
    order = np.argsort(-slots.strength, kind="stable")
    taken = np.zeros(slots.beat.shape[0] + 2 * level.min_gap, dtype=bool)  # padded occupancy
    for r in rows:
        taken[r + level.min_gap] = True
    for i in order.tolist():
        if slots.strength[i] < level.threshold or i % level.grid:
            continue
        lo, hi = i, i + 2 * level.min_gap  # padded window (i - gap + 1 .. i + gap - 1)
        if not taken[lo + 1: hi].any():
            rows.add(i)
            taken[i + level.min_gap] = True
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
    for n, i in enumerate(ordered):
        beat = Fraction(int(round(slots.beat[i] * SLOTS_PER_BEAT)), SLOTS_PER_BEAT)
        if feet.held is not None and i > hold_end:
            feet.held = None  # the hold is over: both feet are free again
        if feet.held is None and slots.strength[i] >= accent and i % SLOTS_PER_BEAT == 0:
            for panel in feet.jump():
                notes.append(AutoNote(beat, panel, NoteKind.TAP, beat))
            continue
        foot, panel = feet.step()
        nxt = ordered[n + 1] if n + 1 < len(ordered) else len(slots.beat)
        length = int(slots.sustain[i] * SLOTS_PER_BEAT)
        end = min(i + length, len(slots.beat) - 1)
        # A hold: on a beat, two beats or longer; at exclusive levels only when no row falls inside it.
        if (level.holds and feet.held is None and length >= 2 * SLOTS_PER_BEAT and i % SLOTS_PER_BEAT == 0
                and (not level.exclusive_holds or nxt > end)):
            end_beat = Fraction(int(round(slots.beat[end] * SLOTS_PER_BEAT)), SLOTS_PER_BEAT)
            notes.append(AutoNote(beat, panel, NoteKind.HOLD, end_beat))
            feet.held, hold_end = foot, end
        else:
            notes.append(AutoNote(beat, panel, NoteKind.TAP, beat))
    return notes


def _meter(level: Level, nps: float) -> int:
    lo, hi = level.meter
    a, b = level.nps
    frac = min(max((nps - a) / (b - a), 0.0), 0.999)
    return lo + int(frac * (hi - lo + 1))


def generate_charts(audio: Audio, grid: BeatGrid, difficulties: tuple[str, ...] | None = None,
                    seed: int = 0) -> list[AutoChart]:
    """Charts of the given difficulties (default: all of ``LEVELS``), each denser than the one before."""
    wanted = difficulties or tuple(lv.name for lv in LEVELS)
    unknown = [d for d in wanted if d not in {lv.name for lv in LEVELS}]
    if unknown:
        raise ValueError(f"unknown difficulty {unknown[0]!r}; expected some of {[lv.name for lv in LEVELS]}")
    slots = measure_slots(audio, grid)
    charts = []
    rows: set[int] = set()
    for level in LEVELS:
        rows = _rows(slots, level, rows)
        if level.name not in wanted:
            continue
        notes = _chart(slots, level, rows, seed)
        beats = sorted({n.beat for n in notes})
        span = float(grid.time_of(float(beats[-1])) - grid.time_of(float(beats[0]))) if len(beats) > 1 else 0.0
        nps = len(beats) / span if span > 0 else 0.0
        charts.append(AutoChart(level.name, _meter(level, nps), tuple(sorted(notes, key=lambda n: (n.beat, n.panel))),
                                nps))
    return charts
