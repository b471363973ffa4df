"""Score weights, possible points, combo, life bar, grades and timing statistics."""

from __future__ import annotations

import numpy as np
import pytest

from game.chart.notes import NoteTrack
from game.play.judge import JudgmentEvent
from game.play.scoring import (
    Combo,
    LifeBar,
    LifeRules,
    ScoreKeeper,
    ScoreWeights,
    grade,
    possible_points,
    timing_stats,
)
from game.play.windows import Judgment
from tests.unit.tracks import FAKE, HOLD, LIFT, MINE, ROLL, TAP, track

J = Judgment




def ev(index: int, judgment: Judgment, t: float = 0.0, offset: float | None = None) -> JudgmentEvent:
    return JudgmentEvent(t, index, judgment, offset)


def test_weights() -> None:
    w = ScoreWeights()
    assert [w.points(j) for j in Judgment] == [3, 2, 1, 0, -4, -8, 6, 0, -8]
    itg = ScoreWeights.itg()
    assert [itg.points(j) for j in Judgment] == [5, 4, 2, 0, -6, -12, 5, 0, -6]


def test_possible_points_count_each_note_of_a_jump_and_each_hold() -> None:
    notes = track((1.0, 0, TAP), (1.0, 3, TAP), (2.0, 1, HOLD, 3.0), (3.0, 2, ROLL, 4.0), (4.0, 0, LIFT),
                  (5.0, 1, MINE), (6.0, 2, FAKE))
    assert possible_points(notes, ScoreWeights()) == 5 * 3 + 2 * 6
    assert possible_points(NoteTrack.empty(), ScoreWeights()) == 0


def test_life_deltas_are_stepmania_defaults() -> None:
    rules = LifeRules()
    expected = [0.008, 0.008, 0.004, 0.0, -0.04, -0.08, 0.008, -0.08, -0.16]
    assert [rules.delta(j) for j in Judgment] == pytest.approx(expected)
    assert rules.start == 0.5


def test_life_clamps_and_fails() -> None:
    bar = LifeBar(LifeRules())
    for _ in range(100):
        bar.apply(J.W1)
    assert bar.value == 1.0
    for _ in range(12):
        bar.apply(J.MISS)
    assert bar.value == pytest.approx(0.04) and not bar.failed
    bar.apply(J.MISS)
    assert bar.value == 0.0 and bar.failed
    bar.apply(J.W1)  # failed: the bar stays empty
    assert bar.value == 0.0


def test_life_without_failing_recovers_from_zero() -> None:
    bar = LifeBar(LifeRules(), fail_enabled=False)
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


def test_jump_row_counts_its_notes_once_complete_and_worst_decides() -> None:
    notes = track((1.0, 0, TAP), (1.0, 3, TAP), (2.0, 0, TAP), (2.0, 3, TAP))
    k = ScoreKeeper(notes)
    k.apply(ev(0, J.W1))
    assert k.combo.count == 0 and k.life.value == 0.5  # row not complete yet
    k.apply(ev(1, J.W3))
    assert k.combo.count == 2 and k.life.value == pytest.approx(0.504)  # worst of the row: W3, once
    k.apply(ev(2, J.W1))
    k.apply(ev(3, J.MISS))
    assert k.combo.count == 0 and k.life.value == pytest.approx(0.504 - 0.08)
    assert k.counts[J.W1] == 2 and k.counts[J.MISS] == 1


def test_percent_score_and_floor_at_zero() -> None:
    notes = track((1.0, 0, TAP), (2.0, 1, TAP), (3.0, 2, HOLD, 4.0))
    k = ScoreKeeper(notes)
    assert k.possible == 15
    k.apply(ev(0, J.W1))
    k.apply(ev(1, J.W2))
    k.apply(ev(2, J.W3))
    k.apply(ev(2, J.HOLD_OK))
    assert k.points == 12 and k.percent == pytest.approx(80.0)
    bad = ScoreKeeper(notes)
    bad.apply(ev(0, J.MISS))
    assert bad.points == -8 and bad.percent == 0.0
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


def test_grades() -> None:
    assert grade(_counts(W1=10, HOLD_OK=2), 100.0, total_taps=10) == "AAAA"
    assert grade(_counts(W1=8, W2=2), 94.0, total_taps=10) == "AAA"
    assert grade(_counts(W1=8, W2=1), 90.0, total_taps=10) == "A"  # not every note judged yet
    assert grade(_counts(W1=9, W2=1, HOLD_NG=1), 93.0, total_taps=10) == "AA"
    assert grade(_counts(W1=9, W2=1, MINE_HIT=1), 92.9, total_taps=10) == "A"
    assert grade(_counts(W1=9, W3=1), 80.0, total_taps=10) == "A"
    assert grade(_counts(W1=5, MISS=5), 65.0, total_taps=10) == "B"
    assert grade(_counts(W1=5, MISS=5), 45.0, total_taps=10) == "C"
    assert grade(_counts(MISS=10), 44.99, total_taps=10) == "D"
    assert grade(_counts(W1=10), 100.0, total_taps=10, failed=True) == "F"
    assert grade(_counts(), 0.0, total_taps=0) == "D"


def test_timing_stats() -> None:
    stats = timing_stats([0.010, -0.020, 0.040])
    assert stats.mean_ms == pytest.approx(10.0)
    assert stats.std_ms == pytest.approx(np.std([10.0, -20.0, 40.0]))
    assert stats.max_abs_ms == pytest.approx(40.0)
    assert timing_stats([]) == (0.0, 0.0, 0.0)
