"""Score, combo, life and grade: StepMania's rules, fed by a judge's ``JudgmentEvent``s.

Percent score (StepMania "percentage scoring"): every judgment adds its weight to
the player's points; the possible points are what a perfect run earns -- the W1
weight for every judged note (taps, hold/roll heads and lifts; each note of a jump
counts on its own, as in SM) plus the Held weight for every hold and roll. The
percent is ``max(0, points) / possible``; it climbs from 0 during play and is final
at the end.

Combo and life are applied per *row* (all judged notes sharing a beat), as SM does:
when a row's last note is judged, the row's worst judgment decides. W1-W3 extend
the combo by the row's note count (OpenITG's ``ComboIsPerRow=false``); W4, W5 and
Miss break it. Hold results and mines change life and points but never the combo.
SM feeds the life bar the row's last-judged tap; we use the worst, which is the same
whenever the row holds a miss.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from game.chart.notes import NoteKind, NoteTrack
from game.play.judge import JudgmentEvent
from game.play.windows import Judgment

_TAP_KINDS = (NoteKind.TAP, NoteKind.HOLD, NoteKind.ROLL, NoteKind.LIFT)
# Grade thresholds below AAA, in percent.
_GRADE_TIERS = (("AA", 93.0), ("A", 80.0), ("B", 65.0), ("C", 45.0))


@dataclass(frozen=True)
class ScoreWeights:
    """Points per judgment for the percent score (the defaults are the house's StepMania rules)."""

    w1: int = 3
    w2: int = 2
    w3: int = 1
    w4: int = 0
    w5: int = -4
    miss: int = -8
    hold_ok: int = 6
    hold_ng: int = 0
    mine_hit: int = -8

    @classmethod
    def itg(cls) -> ScoreWeights:
        """ITG's weights: 5/4/2/0/-6/-12, Held 5, LetGo 0, HitMine -6."""
        return cls(5, 4, 2, 0, -6, -12, 5, 0, -6)

    def points(self, judgment: Judgment) -> int:
        """The weight of one judgment."""
        return getattr(self, judgment.name.lower())  # fields are named after the judgments


@dataclass(frozen=True)
class LifeRules:
    """Life bar changes per judgment (StepMania's defaults) and the starting life."""

    w1: float = 0.008
    w2: float = 0.008
    w3: float = 0.004
    w4: float = 0.0
    w5: float = -0.04
    miss: float = -0.08
    hold_ok: float = 0.008
    hold_ng: float = -0.08
    mine_hit: float = -0.16
    start: float = 0.5

    def delta(self, judgment: Judgment) -> float:
        """The life change for one judgment."""
        return getattr(self, judgment.name.lower())


def possible_points(notes: NoteTrack, weights: ScoreWeights) -> int:
    """What a perfect run scores: W1 for every judged note, Held for every hold and roll."""
    holds = int(notes.mask(NoteKind.HOLD, NoteKind.ROLL).sum())
    return notes.judged_count() * weights.w1 + holds * weights.hold_ok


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


class LifeBar:
    """Life in [0, 1]. With ``fail_enabled``, reaching 0 fails the player and freezes the bar."""

    def __init__(self, rules: LifeRules, fail_enabled: bool = True) -> None:
        self.rules = rules
        self.fail_enabled = fail_enabled
        self.value = rules.start
        self.failed = False

    def apply(self, judgment: Judgment) -> None:
        """Change life by the judgment's delta, clamped to [0, 1]."""
        if self.failed:
            return
        self.value = min(1.0, max(0.0, self.value + self.rules.delta(judgment)))
        if self.value <= 0.0 and self.fail_enabled:
            self.failed = True


def grade(counts: Mapping[Judgment, int], percent: float, *, total_taps: int, failed: bool = False) -> str:
    """The letter grade.

    "F" when failed. AAAA: every one of the ``total_taps`` judged notes W1; AAA: every
    one W2 or better; both also need every hold/roll OK and no mine hit. Otherwise by
    percent: AA >= 93, A >= 80, B >= 65, C >= 45, else D.
    """
    if failed:
        return "F"
    judged = sum(counts.get(j, 0) for j in Judgment if j.is_tap)
    flawless = (
        total_taps > 0
        and judged == total_taps
        and all(counts.get(j, 0) == 0 for j in (Judgment.W3, Judgment.W4, Judgment.W5, Judgment.MISS))
        and counts.get(Judgment.HOLD_NG, 0) == 0
        and counts.get(Judgment.MINE_HIT, 0) == 0
    )
    if flawless:
        return "AAAA" if counts.get(Judgment.W2, 0) == 0 else "AAA"
    for name, threshold in _GRADE_TIERS:
        if percent >= threshold:
            return name
    return "D"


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
    """One player's score state, updated from judgment events in the order they happened."""

    def __init__(
        self,
        notes: NoteTrack,
        weights: ScoreWeights | None = None,
        life: LifeRules | None = None,
        fail_enabled: bool = True,
        grade_rule: Callable[..., str] | None = None,
    ) -> None:
        self.weights = weights or ScoreWeights()
        self.grade_rule = grade_rule or grade
        self.possible = possible_points(notes, self.weights)
        self.total_taps = notes.judged_count()
        self.counts: dict[Judgment, int] = dict.fromkeys(Judgment, 0)
        self.points = 0
        self.combo = Combo()
        self.life = LifeBar(life or LifeRules(), fail_enabled)
        self.offsets: list[float] = []
        self.last: JudgmentEvent | None = None
        self._row = notes.row
        judged = notes.mask(*_TAP_KINDS)
        rows, sizes = np.unique(notes.row[judged], return_counts=True)
        self._row_size = dict(zip(rows.tolist(), sizes.tolist(), strict=True))
        self._row_left = dict(self._row_size)  # notes of each row not judged yet
        self._row_worst: dict[int, Judgment] = {}

    @property
    def percent(self) -> float:
        """Percent score, 0..100."""
        if self.possible <= 0:
            return 0.0
        return 100.0 * max(0, self.points) / self.possible

    @property
    def failed(self) -> bool:
        """True once the life bar emptied with failing enabled."""
        return self.life.failed

    def grade(self) -> str:
        """The grade for what has been judged so far."""
        return self.grade_rule(self.counts, self.percent, total_taps=self.total_taps, failed=self.failed)

    def timing(self) -> TimingStats:
        """Timing statistics of every tap hit so far."""
        return timing_stats(self.offsets)

    def apply(self, event: JudgmentEvent) -> None:
        """Count one judgment; close its row when it is the row's last note."""
        j = event.judgment
        self.counts[j] += 1
        self.points += self.weights.points(j)
        self.last = event
        if not j.is_tap:
            self.life.apply(j)  # hold results and mines: life only, never the combo
            return
        if event.offset is not None and not math.isnan(event.offset):
            self.offsets.append(event.offset)
        row = int(self._row[event.note_index])
        worst = max(self._row_worst.get(row, j), j)
        self._row_left[row] -= 1
        if self._row_left[row] > 0:
            self._row_worst[row] = worst
            return
        self._row_worst.pop(row, None)
        if worst <= Judgment.W3:
            self.combo.extend(self._row_size[row])
        else:
            self.combo.reset()
        self.life.apply(worst)
