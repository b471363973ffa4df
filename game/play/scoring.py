"""Score, combo, life and grade: StepMania's rules, fed by a judge's ``JudgmentEvent``s (``docs/RULES.md``).

A row (the judged notes sharing a beat: a jump) is scored once, when its last note is judged, by its one
judgment (``game.play.rows``): dance points, life and StepMania's judgment counts once per row, the combo
grown by the row's notes (``ComboIsPerRow=false``) when the row judgment continues it, broken otherwise.
Hold results count once per hold, mine hits once per mine; neither touches the combo.

Two weight tables, as in StepMania: the percent score is the dance points (PercentScoreWeight) over the
dance points possible (W1 for every row, Held for every hold and roll), truncated to 0.01 % and never
below 0 (``PlayerStageStats::MakePercentScore``); no dance points are earned once failed. The grade uses
GradeWeight over the same counts (``game.play.grades``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from game.chart.notes import NoteKind, NoteTrack
from game.play.grades import GradeScale
from game.play.judge import JudgmentEvent
from game.play.life import LifeBar, LifeRules
from game.play.rows import row_judgment
from game.play.windows import Judgment

_TAP_KINDS = (NoteKind.TAP, NoteKind.HOLD, NoteKind.ROLL, NoteKind.LIFT)


@dataclass(frozen=True)
class ScoreWeights:
    """Points per judgment (the defaults are StepMania 5's PercentScoreWeight)."""

    w1: int = 3
    w2: int = 2
    w3: int = 1
    w4: int = 0
    w5: int = 0
    miss: int = 0
    hold_ok: int = 3  # Held
    hold_ng: int = 0  # LetGo
    mine_hit: int = -2  # HitMine
    hold_missed: int = 0  # MissedHold

    @classmethod
    def stepmania_grade(cls) -> ScoreWeights:
        """StepMania 5's GradeWeight: 2/2/1/0/-4, Miss -8, Held 6, LetGo 0, HitMine -8."""
        return cls(2, 2, 1, 0, -4, -8, 6, 0, -8)

    @classmethod
    def itg(cls) -> ScoreWeights:
        """ITG's dance points (Simply Love, percent and grade alike): 5/4/2/0/-6, Miss -12, Held 5, HitMine -6."""
        return cls(5, 4, 2, 0, -6, -12, 5, 0, -6)

    @classmethod
    def fa_plus(cls) -> ScoreWeights:
        """Simply Love's FA+ dance points: 5/5/4/2/0, Miss -12, Held 5, HitMine -6 (ITG's, Fantastic split)."""
        return cls(5, 5, 4, 2, 0, -12, 5, 0, -6)

    def points(self, judgment: Judgment) -> int:
        """The weight of one judgment."""
        return getattr(self, judgment.name.lower())  # fields are named after the judgments


@dataclass(frozen=True)
class ScoringRules:
    """How a play is scored, combo'd, given life and graded (the defaults are StepMania 5's)."""

    score_weights: ScoreWeights = field(default_factory=ScoreWeights)
    grade_weights: ScoreWeights = field(default_factory=ScoreWeights.stepmania_grade)
    life: LifeRules = field(default_factory=LifeRules)
    grades: GradeScale = field(default_factory=GradeScale.stepmania)
    combo_worst: Judgment = Judgment.W3  # the worst row judgment that still continues the combo


def chart_rows(notes: NoteTrack) -> dict[int, list[int]]:
    """The judged notes (taps, hold and roll heads, lifts) of each row, by row index."""
    rows: dict[int, list[int]] = {}
    for i in np.flatnonzero(notes.mask(*_TAP_KINDS)).tolist():
        rows.setdefault(int(notes.row[i]), []).append(i)
    return rows


def possible_points(notes: NoteTrack, weights: ScoreWeights) -> int:
    """What a perfect run scores: W1 for every row, Held for every hold and roll."""
    holds = int(notes.mask(NoteKind.HOLD, NoteKind.ROLL).sum())
    return len(chart_rows(notes)) * weights.w1 + holds * weights.hold_ok


def truncated_percent(points: int, possible: int) -> float:
    """StepMania's percent: ``points / possible`` floored to 0.01 %, never below 0 (0 with nothing possible)."""
    if possible <= 0:
        return 0.0
    if points >= possible:
        return 100.0
    return (10000 * max(0, points) // possible) / 100


class Combo:
    """Current and best combo."""

    def __init__(self) -> None:
        self.count = 0
        self.best = 0

    def extend(self, notes: int) -> None:
        """Add ``notes`` to the combo."""
        self.count += notes
        self.best = max(self.best, self.count)

    def reset(self) -> None:
        """Break the combo."""
        self.count = 0


class TimingStats(NamedTuple):
    """Tap timing errors in milliseconds (positive mean = late)."""

    mean_ms: float
    std_ms: float
    max_abs_ms: float


def timing_stats(offsets: Iterable[float]) -> TimingStats:
    """Mean, population standard deviation and max |error| of tap offsets (seconds in, ms out).

    With no hits at all every statistic is 0.
    """
    ms = np.asarray(list(offsets), dtype=np.float64) * 1000.0
    if ms.size == 0:
        return TimingStats(0.0, 0.0, 0.0)
    return TimingStats(float(ms.mean()), float(ms.std()), float(np.abs(ms).max()))


class ScoreKeeper:
    """One player's score state, updated from judgment events in the order they happened.

    ``counts`` are per note (every tap judgment, hold result and mine hit); ``rows`` are StepMania's own
    counts (one per row for W1..Miss, one per hold result and mine hit), which the score and grade use.
    """

    def __init__(self, notes: NoteTrack, rules: ScoringRules | None = None, fail_enabled: bool = True) -> None:
        self.rules = rules or ScoringRules()
        self.weights = self.rules.score_weights
        self.possible = possible_points(notes, self.weights)
        self.possible_grade = possible_points(notes, self.rules.grade_weights)
        self.total_taps = notes.judged_count()
        self.counts: dict[Judgment, int] = dict.fromkeys(Judgment, 0)
        self.rows: dict[Judgment, int] = dict.fromkeys(Judgment, 0)
        self.points = 0
        self.combo = Combo()
        self.life = LifeBar(self.rules.life, fail_enabled)
        self.offsets: list[float] = []
        self.last: JudgmentEvent | None = None
        self._notes = notes
        self._row_of = notes.row
        self._rows = chart_rows(notes)
        self._left = {row: len(members) for row, members in self._rows.items()}  # notes not judged yet
        self._judged: dict[int, tuple[Judgment, float | None]] = {}  # note -> (judgment, offset), open rows

    @property
    def percent(self) -> float:
        """Percent score, 0..100, as StepMania shows it (truncated to 0.01 %)."""
        return truncated_percent(self.points, self.possible)

    @property
    def grade_percent(self) -> float:
        """Grade points earned over grade points possible, in percent (may be negative)."""
        if self.possible_grade <= 0:
            return 0.0
        earned = sum(n * self.rules.grade_weights.points(j) for j, n in self.rows.items())
        return 100.0 * earned / self.possible_grade

    @property
    def failed(self) -> bool:
        """True once the life bar emptied with failing enabled."""
        return self.life.failed

    def grade(self) -> str:
        """The grade for what has been judged so far."""
        return self.rules.grades.grade(self.rows, self.grade_percent, failed=self.failed)

    def timing(self) -> TimingStats:
        """Timing statistics of every tap hit so far."""
        return timing_stats(self.offsets)

    def apply(self, event: JudgmentEvent) -> None:
        """Count one judgment; score its row when it is the row's last note."""
        j = event.judgment
        self.counts[j] += 1
        if not j.is_tap:
            self._apply_other(event)
            return
        if event.offset is not None and not math.isnan(event.offset):
            self.offsets.append(event.offset)
        row = int(self._row_of[event.note_index])
        self._judged[event.note_index] = (j, event.offset)
        self._left[row] -= 1
        if self._left[row] == 0:
            self._score_row(row, event)

    def _apply_other(self, event: JudgmentEvent) -> None:
        """A hold result or a mine hit: counted, scored and given life on its own, never the combo."""
        j = event.judgment
        self.rows[j] += 1
        self._earn(j)
        self.life.apply(j)
        if j != Judgment.HOLD_MISSED:  # StepMania shows no judgment for a missed hold
            self.last = event

    def _score_row(self, row: int, event: JudgmentEvent) -> None:
        members = self._rows[row]
        panel = self._notes.panel
        judged = [(int(panel[i]), *self._judged.pop(i)) for i in members]
        j, offset = row_judgment(judged)
        self.rows[j] += 1
        self._earn(j)
        if j <= self.rules.combo_worst:
            self.combo.extend(len(members))
        else:
            self.combo.reset()
        self.life.apply(j)
        self.last = JudgmentEvent(event.t, event.note_index, j, offset)

    def _earn(self, judgment: Judgment) -> None:
        if not self.failed:
            self.points += self.weights.points(judgment)
