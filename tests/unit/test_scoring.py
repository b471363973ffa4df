"""Score weights, possible points, combo, life bar, grades and timing statistics."""

from __future__ import annotations

import numpy as np
import pytest

from game.chart.notes import NoteTrack
from game.play.grades import GradeScale
from game.play.judge import JudgmentEvent
from game.play.life import LifeBar, LifeRules
from game.play.scoring import Combo, ScoreKeeper, ScoreWeights, possible_points, timing_stats
from game.play.windows import Judgment
from tests.unit.tracks import FAKE, HOLD, LIFT, MINE, ROLL, TAP, track

J = Judgment




def ev(index: int, judgment: Judgment, t: float = 0.0, offset: float | None = None) -> JudgmentEvent:
    return JudgmentEvent(t, index, judgment, offset)


def test_weights() -> None:
    """Judgment order: W1..W5, Miss, Held, LetGo, HitMine, MissedHold."""
    w = ScoreWeights()
    assert [w.points(j) for j in Judgment] == [3, 2, 1, 0, 0, 0, 3, 0, -2, 0]
    g = ScoreWeights.stepmania_grade()
    assert [g.points(j) for j in Judgment] == [2, 2, 1, 0, -4, -8, 6, 0, -8, 0]
    itg = ScoreWeights.itg()
    assert [itg.points(j) for j in Judgment] == [5, 4, 2, 0, -6, -12, 5, 0, -6, 0]


def test_possible_points_count_each_row_once_and_each_hold() -> None:
    notes = track((1.0, 0, TAP), (1.0, 3, TAP), (2.0, 1, HOLD, 3.0), (3.0, 2, ROLL, 4.0), (4.0, 0, LIFT),
                  (5.0, 1, MINE), (6.0, 2, FAKE))
    assert possible_points(notes, ScoreWeights()) == 4 * 3 + 2 * 3  # four rows (the jump is one), two holds
    assert possible_points(NoteTrack.empty(), ScoreWeights()) == 0


def test_life_deltas_are_stepmania_defaults() -> None:
    rules = LifeRules()
    expected = [0.008, 0.008, 0.004, 0.0, -0.04, -0.08, 0.008, -0.08, -0.16, 0.0]
    assert [rules.delta(j) for j in Judgment] == pytest.approx(expected)
    assert rules.start == 0.5


def test_life_clamps_and_fails() -> None:
    bar = LifeBar(LifeRules())
    for _ in range(100):
        bar.apply(J.W1)
    assert bar.value == 1.0
    bar.apply(J.MISS)  # full: the loss is at least 0.10
    assert bar.value == pytest.approx(0.90)
    for _ in range(11):
        bar.apply(J.MISS)
    assert bar.value == pytest.approx(0.02, abs=1e-6) and not bar.failed  # float32, as StepMania adds life
    bar.apply(J.MISS)
    assert bar.value == 0.0 and bar.failed
    bar.apply(J.W1)  # failed: the bar stays empty
    assert bar.value == 0.0


def test_life_without_failing_recovers_from_zero() -> None:
    bar = LifeBar(LifeRules(regen_after_miss=0), fail_enabled=False)
    for _ in range(4):
        bar.apply(J.MINE_HIT)
    assert bar.value == 0.0 and not bar.failed
    bar.apply(J.W3)
    assert bar.value == pytest.approx(0.004)


def test_combo() -> None:
    c = Combo()
    c.extend(3)
    c.reset()
    c.extend(2)
    assert (c.count, c.best) == (2, 3)


def test_keeper_combo_rules() -> None:
    notes = track(*[(float(k), 0, TAP) for k in range(6)], (10.0, 1, HOLD, 11.0), (12.0, 2, MINE))
    k = ScoreKeeper(notes)
    for i, j in enumerate([J.W1, J.W2, J.W3]):
        k.apply(ev(i, j))
    assert k.combo.count == 3
    k.apply(ev(3, J.W4))  # W4 breaks
    assert k.combo.count == 0 and k.combo.best == 3
    k.apply(ev(4, J.W1))
    k.apply(ev(5, J.W5))
    assert k.combo.count == 0
    k.apply(ev(6, J.W1))
    k.apply(ev(6, J.HOLD_NG))  # a dropped hold does not break
    k.apply(ev(7, J.MINE_HIT))  # nor does a mine
    assert k.combo.count == 1


def test_jump_row_is_scored_once_complete_by_its_last_hit_note() -> None:
    notes = track((1.0, 0, TAP), (1.0, 3, TAP), (2.0, 0, TAP), (2.0, 3, TAP))
    k = ScoreKeeper(notes)
    k.apply(ev(0, J.W1, 1.0, 0.0))
    assert k.combo.count == 0 and k.life.value == 0.5  # row not complete yet
    k.apply(ev(1, J.W3, 1.06, 0.06))
    assert k.combo.count == 2 and k.life.value == pytest.approx(0.504)  # the later hit (W3) decides, once
    k.apply(ev(2, J.W1, 2.0, 0.0))
    k.apply(ev(3, J.MISS, 2.5))
    assert k.combo.count == 0 and k.life.value == pytest.approx(0.504 - 0.08)
    assert k.counts[J.W1] == 2 and k.counts[J.MISS] == 1  # per note
    assert k.rows[J.W3] == 1 and k.rows[J.MISS] == 1 and k.rows[J.W1] == 0  # per row, as StepMania counts


def test_percent_score_and_floor_at_zero() -> None:
    notes = track((1.0, 0, TAP), (2.0, 1, TAP), (3.0, 2, HOLD, 4.0))
    k = ScoreKeeper(notes)
    assert k.possible == 3 * 3 + 3
    k.apply(ev(0, J.W1, offset=0.0))
    k.apply(ev(1, J.W2, offset=0.03))
    k.apply(ev(2, J.W3, offset=0.06))
    k.apply(ev(2, J.HOLD_OK))
    assert k.points == 3 + 2 + 1 + 3 and k.percent == 75.0
    bad = ScoreKeeper(notes, rules=None)
    bad.apply(ev(0, J.MISS))
    bad.apply(ev(1, J.MINE_HIT))
    assert bad.points == -2 and bad.percent == 0.0
    assert ScoreKeeper(NoteTrack.empty()).percent == 0.0


def test_offsets_and_last_judgment() -> None:
    k = ScoreKeeper(track((1.0, 0, TAP), (2.0, 0, TAP)))
    k.apply(ev(0, J.W2, 1.03, 0.03))
    k.apply(ev(1, J.MISS, 2.18))
    assert k.offsets == [0.03]
    assert k.last == ev(1, J.MISS, 2.18)


def _counts(**kw: int) -> dict[Judgment, int]:
    out = dict.fromkeys(Judgment, 0)
    out.update({J[name]: n for name, n in kw.items()})
    return out


def test_stepmania_grades() -> None:
    sm = GradeScale.stepmania()
    assert sm.grade(_counts(W1=10, HOLD_OK=2), 100.0) == "AAAA"
    assert sm.grade(_counts(W1=8, W2=2), 100.0) == "AAA"  # W1 and W2 weigh the same in the grade
    assert sm.grade(_counts(W1=9, W2=1, HOLD_NG=1), 97.0) == "AA"  # a LetGo spoils the full combo
    assert sm.grade(_counts(W1=10, MINE_HIT=1), 96.0) == "AAAA"  # mines do not count for the full combo
    assert sm.grade(_counts(W1=9, W3=1), 100.0) == "AA"  # no full combo of W2: capped at AA
    assert sm.grade(_counts(W1=9, W3=1), 80.0) == "A"
    assert sm.grade(_counts(W1=5, MISS=5), 65.0) == "B"
    assert sm.grade(_counts(W1=5, MISS=5), 45.0) == "C"
    assert sm.grade(_counts(MISS=10), 44.99) == "D"
    assert sm.grade(_counts(W1=10), 100.0, failed=True) == "F"
    assert sm.grade(_counts(), 0.0) == "D"


def test_simply_love_grades_are_by_percent_only() -> None:
    sl = GradeScale.simply_love()
    assert sl.grade(_counts(W1=10), 100.0) == "****"
    assert sl.grade(_counts(W1=9, W2=1), 99.0) == "***"
    assert sl.grade(_counts(W1=9, MISS=1), 98.0) == "**"
    assert [sl.grade(_counts(), p) for p in (96.0, 94.0, 92.0, 89.0, 86.0, 83.0, 80.0, 76.0, 72.0, 68.0,
                                              64.0, 60.0, 55.0, 54.99)] == [
        "*", "S+", "S", "S-", "A+", "A", "A-", "B+", "B", "B-", "C+", "C", "C-", "D"]


def test_timing_stats() -> None:
    stats = timing_stats([0.010, -0.020, 0.040])
    assert stats.mean_ms == pytest.approx(10.0)
    assert stats.std_ms == pytest.approx(np.std([10.0, -20.0, 40.0]))
    assert stats.max_abs_ms == pytest.approx(40.0)
    assert timing_stats([]) == (0.0, 0.0, 0.0)
