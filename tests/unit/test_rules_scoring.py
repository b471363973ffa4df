"""docs/RULES.md rules 1 and 3: two weight tables, StepMania's grades, jumps scored once per row.

Every expectation is worked out by hand from the source's tables (the comments show the sums).
"""

from __future__ import annotations

import pytest

from game.input.events import PanelEvent
from game.play.presets import judge_preset
from game.play.scoring import truncated_percent
from game.play.session import PlaySession
from game.play.windows import Judgment
from tests.unit.tracks import MINE, TAP, track


def press(panel: int, t: float) -> list[PanelEvent]:
    """A step: down at ``t``, up 20 ms later."""
    return [PanelEvent(0, panel, True, t), PanelEvent(0, panel, False, t + 0.02)]


def played(notes, events: list[PanelEvent], preset: str = "stepmania") -> dict:
    session = PlaySession.for_preset(notes, judge_preset(preset))
    session.feed(events)
    session.advance(1000.0)
    return session.report(0)


def stream(n: int, gap: float = 0.25) -> tuple:
    """``n`` single taps, ``gap`` seconds apart, walking the four panels."""
    return tuple((1.0 + gap * k, k % 4, TAP) for k in range(n))


def test_299_w2_and_one_w3_grade_aa_at_66_55_percent() -> None:
    notes = track(*stream(300))
    events = [e for k in range(300) for e in press(k % 4, 1.0 + 0.25 * k + (0.06 if k == 150 else 0.03))]
    report = played(notes, events)
    assert report["row_judgments"]["W2"] == 299 and report["row_judgments"]["W3"] == 1
    # PercentScoreWeight: (299 x 2 + 1 x 1) / (300 x 3) = 599 / 900 = 66.5555...%; StepMania truncates to
    # 0.01 % (PlayerStageStats::MakePercentScore), so it shows 66.55 (the 66.56 is the rounded value).
    assert report["dance_points"] == {"actual": 599, "possible": 900}
    assert report["score_percent"] == 66.55
    # GradeWeight: (299 x 2 + 1 x 1) / (300 x 2) = 99.83 %: AA, not AAA, since a W3 spoils the W2 full combo.
    assert report["grade_percent"] == pytest.approx(100 * 599 / 600)
    assert report["grade"] == "AA"


def test_w1_everywhere_and_one_mine_hit_is_still_aaaa() -> None:
    notes = track(*stream(12), (1.6, 3, MINE))  # the mine sits between two taps on its own panel
    events = [e for k in range(12) for e in press(k % 4, 1.0 + 0.25 * k)] + press(3, 1.61)
    events.sort(key=lambda e: e.t)
    report = played(notes, events)
    assert report["judgments"]["W1"] == 12 and report["judgments"]["HitMine"] == 1
    # percent: (12 x 3 - 2) / 36 = 94.44 %; grade points (12 x 2 - 8) / 24 = 66.7 %, but a full combo of W1
    # is AAAA whatever the percent: mines do not count for it (MineHitIncrementsMissCombo=false).
    assert report["score_percent"] == 94.44
    assert report["grade_percent"] == pytest.approx(100 * 16 / 24)
    assert report["grade"] == "AAAA"


def test_a_jump_w2_then_w1_is_one_w1_row() -> None:
    notes = track((1.0, 0, TAP), (1.0, 3, TAP))
    report = played(notes, press(0, 0.97) + press(3, 1.0))  # W2 early on the left, then W1 on the right
    assert report["judgments"]["W2"] == 1 and report["judgments"]["W1"] == 1  # per note
    assert report["row_judgments"]["W1"] == 1 and report["row_judgments"]["W2"] == 0  # the row: W1, once
    assert report["score_percent"] == 100.0 and report["grade"] == "AAAA"  # 3/3 (per note it was 5/6: 83.3 %)
    assert report["max_combo"] == 2  # the combo grows by the row's notes
    late = played(notes, press(0, 1.0) + press(3, 1.03))  # W1, then W2 late: the later hit decides
    assert late["row_judgments"]["W2"] == 1 and late["score_percent"] == 66.66  # 2/3, truncated


def test_a_jump_with_one_note_missed_is_a_miss_row() -> None:
    notes = track((1.0, 0, TAP), (1.0, 3, TAP), (2.0, 1, TAP))
    report = played(notes, press(0, 1.0) + press(1, 2.0))
    assert report["row_judgments"]["Miss"] == 1 and report["row_judgments"]["W1"] == 1
    assert report["max_combo"] == 1  # the Miss row broke the combo; the tap after it made 1
    assert report["score_percent"] == 50.0  # (0 + 3) / (2 rows x 3)


def test_percent_truncates_and_floors_at_zero() -> None:
    assert truncated_percent(599, 900) == 66.55
    assert truncated_percent(2, 3) == 66.66
    assert truncated_percent(-5, 10) == 0.0
    assert truncated_percent(10, 10) == 100.0
    assert truncated_percent(0, 0) == 0.0


def test_no_dance_points_once_failed() -> None:
    # 20 misses fail the bar on the seventh (0.5 - 7 x 0.08 < 0); the W1s pressed after that earn nothing.
    notes = track(*stream(20))
    events = [e for k in range(10, 20) for e in press(k % 4, 1.0 + 0.25 * k)]
    session = PlaySession.for_preset(notes, judge_preset("stepmania"))
    session.feed(events)
    session.advance(1000.0)
    report = session.report(0)
    assert report["failed"] and report["grade"] == "F"
    assert report["judgments"]["W1"] == 10  # still counted, as StepMania counts them
    assert report["dance_points"]["actual"] == 0


def test_the_stepmania_preset_has_both_tables() -> None:
    rules = judge_preset("stepmania").scoring
    assert [rules.score_weights.points(j) for j in Judgment] == [3, 2, 1, 0, 0, 0, 3, 0, -2, 0]
    assert [rules.grade_weights.points(j) for j in Judgment] == [2, 2, 1, 0, -4, -8, 6, 0, -8, 0]
    assert [(name, cut) for name, cut in rules.grades.tiers[2:6]] == [("AA", 93.0), ("A", 80.0), ("B", 65.0),
                                                                       ("C", 45.0)]
