"""docs/RULES.md rules 4 and 5: a missed hold head, the full-life penalty, no regain after a miss, start, fail.

Every life value below is added up by hand from the preset's LifePercentChange table.
"""

from __future__ import annotations

import pytest

from game.config import Settings
from game.input.events import PanelEvent
from game.play.life import LifeBar
from game.play.presets import judge_preset
from game.play.session import PlaySession
from game.play.windows import Judgment
from game.screens.option_rows import option_rows
from tests.unit.tracks import HOLD, TAP, track

J = Judgment


def test_a_missed_hold_head_costs_a_miss_and_nothing_more_at_the_tail() -> None:
    notes = track((1.0, 0, HOLD, 3.0))
    for name, miss in (("stepmania", 0.08), ("itg", 0.10), ("fa+", 0.10)):
        session = PlaySession.for_preset(notes, judge_preset(name))
        session.advance(1.6)  # the head is missed past the widest window (0.5 s / 0.3515 s)
        assert session.live(0).life == pytest.approx(0.5 - miss), name
        session.advance(3.0)
        assert session.report(0)["judgments"]["MissedHold"] == 0, "the hold is judged at its tail"
        session.advance(3.1)
        report = session.report(0)
        assert report["judgments"]["Miss"] == 1 and report["judgments"]["MissedHold"] == 1
        assert report["judgments"]["LetGo"] == 0
        assert session.live(0).life == pytest.approx(0.5 - miss), "MissedHold changes life by 0"
        assert report["dance_points"]["actual"] == (0 if name == "stepmania" else -12)  # Miss; MissedHold 0


def _full(bar: LifeBar) -> None:
    while bar.value < 1.0:
        bar.apply(J.W1)
    assert bar.value == 1.0 and bar.regen_wait == 0


def test_at_full_life_any_loss_is_at_least_a_tenth() -> None:
    bar = LifeBar(judge_preset("stepmania").life)
    _full(bar)
    bar.apply(J.W5)  # -0.04, made -0.10 at full life (HarshHotLifePenalty)
    assert bar.value == pytest.approx(0.90)
    bar.apply(J.W5)  # no longer full: -0.04
    assert bar.value == pytest.approx(0.86)
    _full(bar := LifeBar(judge_preset("stepmania").life))
    bar.apply(J.MINE_HIT)  # -0.16 already loses more than 0.10
    assert bar.value == pytest.approx(0.84)
    _full(bar := LifeBar(judge_preset("itg").life))
    bar.apply(J.HOLD_NG)  # a LetGo at full life is exactly -0.10 (ITG's -0.08 otherwise)
    assert bar.value == pytest.approx(0.90)
    _full(bar := LifeBar(judge_preset("itg").life))
    bar.apply(J.W4)  # no loss, no penalty
    assert bar.value == 1.0


def test_no_life_is_regained_for_the_next_judgments_after_a_miss() -> None:
    # StepMania 5: RegenComboAfterMiss 5, MaxRegenComboAfterMiss 5. After a miss the count is 5; each
    # non-losing judgment takes one off first and gains nothing while it is still above 0: four W1s gain
    # nothing, the fifth gains 0.008.
    bar = LifeBar(judge_preset("stepmania").life)
    bar.apply(J.MISS)
    assert bar.value == pytest.approx(0.42)
    for _ in range(4):
        bar.apply(J.W1)
    assert bar.value == pytest.approx(0.42)
    bar.apply(J.W1)
    assert bar.value == pytest.approx(0.428)
    # Two misses in a row: StepMania caps the count at 5, Simply Love's ITG at 10 (9 W1s gain nothing).
    sm, itg = LifeBar(judge_preset("stepmania").life), LifeBar(judge_preset("itg").life)
    for bar in (sm, itg):
        bar.apply(J.MISS)
        bar.apply(J.MISS)
        for _ in range(4):
            bar.apply(J.W1)
    assert sm.value == pytest.approx(0.5 - 0.16) and itg.value == pytest.approx(0.5 - 0.20)
    sm.apply(J.W1)
    assert sm.value == pytest.approx(0.348)
    for _ in range(5):
        itg.apply(J.W1)
    assert itg.value == pytest.approx(0.30), "nine W1s after two ITG misses gain nothing"
    itg.apply(J.W1)
    assert itg.value == pytest.approx(0.308), "the tenth is the first to gain"


def test_life_starts_at_half_and_fails_at_zero_unless_failing_is_off() -> None:
    for preset in ("stepmania", "itg", "fa+"):
        assert LifeBar(judge_preset(preset).life).value == 0.5
    notes = track(*[(1.0 + 0.25 * k, k % 4, TAP) for k in range(8)])
    on = PlaySession.for_preset(notes, judge_preset("itg"))
    on.advance(2.36)  # five misses (each 0.3515 s late): 0.5 - 5 x 0.10, which in StepMania's 32-bit
    assert not on.live(0).failed and 0 < on.live(0).life < 1e-7  # arithmetic leaves 1.5e-8, not 0
    on.advance(100.0)  # the sixth empties it
    assert on.report(0)["failed"] and on.live(0).life == 0.0 and on.report(0)["judgments"]["Miss"] == 8
    off = PlaySession.for_preset(notes, judge_preset("itg"), fail_enabled=False)
    off.feed([PanelEvent(0, 0, True, 100.0)])
    off.advance(100.0)
    assert not off.report(0)["failed"] and off.report(0)["grade"] == "D"


def test_failing_can_be_turned_off_in_the_options() -> None:
    row = next(r for r in option_rows(lambda: ("simple",)) if getattr(r, "attr", None) == "fail_enabled")
    settings = Settings()
    assert row.value(settings) == "on"
    row.adjust(settings, 1, False)
    assert settings.fail_enabled is False and row.value(settings) == "off"
