"""Step charts from a composition's known events: Beginner, Easy, Medium and Hard dance-single.

Rows come only from musical events (kicks and snares, then melody and bass onsets), so every
arrow sits exactly on a sound. Panels are picked by a two-foot model: feet alternate, each foot
stands on one panel and never steps where the other stands, the left foot keeps to the left and
down/up panels and the right foot to the right and down/up panels (crossovers only, rarely, in
Hard). Holds follow sustained melody/bass notes, jumps land on cymbal accents, Hard adds mines.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from enum import IntEnum
from fractions import Fraction

import numpy as np

from game.audio.compose import Composition, MusicEvent
from game.chart.autochart_feet import DOWN, LEFT, RIGHT, UP, pick_jump, pick_panel
from game.chart.notes import PANELS, NoteKind
from game.messages import quoted

__all__ = ["DIFFICULTIES", "METER_RANGES", "Foot", "StepChart", "StepNote", "generate", "generate_all"]

DIFFICULTIES = ("Beginner", "Easy", "Medium", "Hard")
METER_RANGES = {"Beginner": (1, 2), "Easy": (3, 4), "Medium": (5, 7), "Hard": (8, 10)}


class Foot(IntEnum):
    """Which foot the model steps a note with (mines are stepped by nobody)."""

    NONE = 0
    LEFT = 1
    RIGHT = 2


@dataclass(frozen=True)
class _Rules:
    """What one difficulty allows."""

    sources: tuple[str, ...]  # event parts that make rows
    grid: Fraction  # rows only on multiples of this many beats
    min_gap: Fraction  # beats between rows, at least
    max_run: int  # most rows in a row at ``grid`` spacing
    hold_min: Fraction  # sustained notes at least this long (beats) become holds
    exclusive_holds: bool  # no other step while a hold is down
    hold_gap: int  # beats from one hold's end to the next hold, at least
    jumps: str  # "none", "sections" (accents that start a section) or "accents" (every cymbal)
    crossover_weight: float  # chance weight of a crossover panel (0: never)
    mine_every: int  # beats between mines, at least (0: no mines)
    nps_steps: tuple[float, ...]  # notes-per-second thresholds that raise the meter above its minimum


_Q, _E = Fraction(1), Fraction(1, 2)  # quarter and eighth notes, in beats
_RULES = {
    "Beginner": _Rules(("kick",), _Q, 2 * _Q, 1, 2 * _Q, True, 8, "none", 0.0, 0, (0.75,)),
    "Easy": _Rules(("kick", "snare"), _Q, _Q, 4, 2 * _Q, True, 8, "none", 0.0, 0, (1.5,)),
    "Medium": _Rules(("kick", "snare", "lead"), _E, _E, 2, 3 * _E, False, 4, "sections", 0.0, 0, (2.4, 2.9)),
    "Hard": _Rules(("kick", "snare", "lead", "bass"), _E, _E, 8, _Q, False, 4, "accents", 0.08, 6,
                   (3.6, 4.2)),
}
_HOLD_PARTS = ("lead", "bass")


@dataclass(frozen=True)
class StepNote:
    """One chart note: ``end_beat == beat`` except for holds; ``foot`` as the model stepped it."""

    beat: Fraction
    panel: int
    kind: NoteKind
    end_beat: Fraction
    foot: Foot


@dataclass(frozen=True)
class StepChart:
    """A generated dance-single chart, notes sorted by (beat, panel)."""

    difficulty: str
    meter: int
    notes: tuple[StepNote, ...]


def _rows(events: tuple[MusicEvent, ...], rules: _Rules, first_beat: Fraction,
          accents: set[Fraction]) -> list[Fraction]:
    """Beats that get a step: source onsets on the grid, thinned to the gap and run limits.

    ``accents`` (planned jumps) always stay: they sit on the grid, so they only ever lengthen a run.
    """
    onsets = sorted({e.beat for e in events if e.part in rules.sources and e.beat % rules.grid == 0
                     and e.beat >= first_beat} | {a for a in accents if a >= first_beat})
    kept: list[Fraction] = []
    run = 1
    for beat in onsets:
        if kept:
            gap = beat - kept[-1]
            if beat not in accents and (gap < rules.min_gap or (gap == rules.grid and run >= rules.max_run)):
                continue
            run = run + 1 if gap == rules.grid else 1
        kept.append(beat)
    return kept


class _Feet:
    """The foot model's state: where each foot stands, which stepped last, what is held."""

    def __init__(self, rules: _Rules, rng: np.random.Generator) -> None:
        self.rules = rules
        self.rng = rng
        self.on = {Foot.LEFT: -1, Foot.RIGHT: -1}  # -1: not on a panel yet
        self.last = Foot.RIGHT  # so the first step is the left foot's
        self.held: tuple[Foot, int, Fraction] | None = None  # foot, panel, end beat

    def holding(self, beat: Fraction) -> bool:
        return self.held is not None and beat <= self.held[2]

    def step(self, trend: int) -> tuple[Foot, int]:
        """Move the next foot; ``trend`` > 0 favours the up panel (melody rising), < 0 the down panel."""
        foot = Foot.LEFT if self.last == Foot.RIGHT else Foot.RIGHT
        if self.held is not None:
            foot = Foot.LEFT if self.held[0] == Foot.RIGHT else Foot.RIGHT  # the free foot does it all
        home, cross = (LEFT, RIGHT) if foot == Foot.LEFT else (RIGHT, LEFT)
        weights = {home: 2.0, DOWN: 1.0 + (trend < 0), UP: 1.0 + (trend > 0),
                   cross: self.rules.crossover_weight}
        if self.on[foot] in weights:
            weights[self.on[foot]] *= 0.5  # prefer moving to stamping on the same panel
        other = Foot.RIGHT if foot == Foot.LEFT else Foot.LEFT
        weights.pop(self.on[other], None)  # the other foot stands there
        panel = pick_panel(self.rng, weights)
        self.on[foot] = panel
        self.last = foot
        return foot, panel

    def jump(self) -> tuple[int, int]:
        left, right = pick_jump(self.rng)
        self.on = {Foot.LEFT: left, Foot.RIGHT: right}
        self.last = Foot.RIGHT
        return left, right


def _meter(difficulty: str, chart_notes: list[StepNote], composition: Composition) -> int:
    """The difficulty's meter: its minimum, plus one for each density threshold the chart passes."""
    lo, hi = METER_RANGES[difficulty]
    rows = sorted({n.beat for n in chart_notes if n.kind != NoteKind.MINE})
    if len(rows) < 2:
        return lo
    tempo = composition.spec.tempo
    nps = len(rows) / (tempo.time_at(rows[-1]) - tempo.time_at(rows[0]))
    return min(hi, lo + sum(nps >= t for t in _RULES[difficulty].nps_steps))


def _mines(composition: Composition, notes: list[StepNote], rules: _Rules, rng: np.random.Generator,
           first_beat: Fraction) -> list[StepNote]:
    """Mines on free hi-hat 8ths, on a panel neither the step before nor the step after uses."""
    row_panels: dict[Fraction, set[int]] = {}
    for n in notes:
        row_panels.setdefault(n.beat, set()).add(n.panel)
    holds = [n for n in notes if n.kind == NoteKind.HOLD]
    beats = sorted(row_panels)
    mines: list[StepNote] = []
    last_mine = Fraction(-rules.mine_every)
    hats = {e.beat for e in composition.events if e.part in ("hat", "open_hat") and e.beat % rules.grid == 0}
    for b in sorted(hats):
        i = bisect.bisect_left(beats, b)  # beats[i - 1] is the row before b, beats[i] the one after
        if b < first_beat or b in row_panels or b - last_mine < rules.mine_every or not 0 < i < len(beats):
            continue
        banned = row_panels[beats[i - 1]] | row_panels[beats[i]]
        banned |= {h.panel for h in holds if h.beat <= b <= h.end_beat}
        free = [p for p in range(PANELS) if p not in banned]
        if free:
            mines.append(StepNote(b, int(rng.choice(free)), NoteKind.MINE, b, Foot.NONE))
            last_mine = b
    return mines


def _jump_beats(composition: Composition, jumps: str) -> set[Fraction]:
    """Cymbal accents that get a jump: every one, only those that start a section, or none."""
    crashes = {e.beat for e in composition.events if e.part == "crash"}
    if jumps == "sections":
        return crashes & {b for _, b in composition.section_starts}
    return crashes if jumps == "accents" else set()


def generate(composition: Composition, difficulty: str) -> StepChart:
    """The chart of one difficulty, deterministic (seeded by the song). Steps start after the intro."""
    if difficulty not in _RULES:
        raise ValueError(f"unknown difficulty {quoted(difficulty)}; expected one of {DIFFICULTIES}")
    rules = _RULES[difficulty]
    rng = np.random.default_rng([composition.spec.seed, DIFFICULTIES.index(difficulty)])
    first_beat = composition.section_starts[1][1] if len(composition.section_starts) > 1 else Fraction(0)
    by_beat: dict[Fraction, list[MusicEvent]] = {}
    for e in composition.events:
        by_beat.setdefault(e.beat, []).append(e)
    jump_beats = _jump_beats(composition, rules.jumps)
    feet = _Feet(rules, rng)
    notes: list[StepNote] = []
    last_pitch = 0
    last_hold_end = Fraction(-rules.hold_gap)
    for beat in _rows(composition.events, rules, first_beat, jump_beats):
        if feet.held is not None and beat > feet.held[2]:
            feet.held = None
        if feet.holding(beat) and rules.exclusive_holds:
            continue
        here = by_beat[beat]
        if beat in jump_beats and not feet.holding(beat):
            for foot, panel in zip((Foot.LEFT, Foot.RIGHT), feet.jump(), strict=True):
                notes.append(StepNote(beat, panel, NoteKind.TAP, beat, foot))
            continue
        melody = [e.pitch for e in here if e.part == "lead"]
        trend = 0 if not melody or not last_pitch else int(np.sign(melody[0] - last_pitch))
        last_pitch = melody[0] if melody else last_pitch
        foot, panel = feet.step(trend)
        sustained = [e for e in here if e.part in _HOLD_PARTS and e.length >= rules.hold_min]
        end = max((e.end_beat for e in sustained), default=beat)
        if (sustained and not feet.holding(beat) and beat - last_hold_end >= rules.hold_gap
                and not any(beat < j <= end for j in jump_beats)):  # a hold yields to a coming jump
            notes.append(StepNote(beat, panel, NoteKind.HOLD, end, foot))
            feet.held = (foot, panel, end)
            last_hold_end = end
        else:
            notes.append(StepNote(beat, panel, NoteKind.TAP, beat, foot))
    if rules.mine_every:
        notes += _mines(composition, notes, rules, rng, first_beat)
    notes.sort(key=lambda n: (n.beat, n.panel))
    return StepChart(difficulty, _meter(difficulty, notes, composition), tuple(notes))


def generate_all(composition: Composition) -> tuple[StepChart, ...]:
    """Beginner, Easy, Medium and Hard charts of a composition."""
    return tuple(generate(composition, d) for d in DIFFICULTIES)
