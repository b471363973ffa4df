"""docs/RULES.md rules 6 and 7: which note a press takes, mines, and when a note is declared missed."""

from __future__ import annotations

import pytest

from game.input.events import PanelEvent
from game.play.judge import Judge
from game.play.presets import judge_preset
from game.play.windows import Judgment, TimingWindows
from tests.unit.tracks import LIFT, MINE, TAP, track

J = Judgment
SM = TimingWindows.stepmania()


def run(notes, events, windows: TimingWindows = SM, mines_on_press: bool = True) -> Judge:
    judge = Judge(notes, windows, mines_on_press=mines_on_press)
    for e in sorted(events, key=lambda e: e.t):
        judge.process(e)
    judge.advance(100.0)
    return judge


def step(panel: int, t: float, up: float = 0.02) -> list[PanelEvent]:
    return [PanelEvent(0, panel, True, t), PanelEvent(0, panel, False, t + up)]


def kinds(judge: Judge) -> list[tuple[int, Judgment]]:
    return [(e.note_index, e.judgment) for e in judge.events]


def test_a_tie_goes_to_the_later_note() -> None:
    judge = run(track((1.0, 2, TAP), (1.2, 2, TAP)), step(2, 1.1))
    assert kinds(judge)[0] == (1, J.W4)  # 0.1 s early on the second note; the first is missed later
    assert kinds(judge)[1] == (0, J.MISS)


def test_a_press_takes_one_note_a_mine_it_is_nearest_to() -> None:
    notes = track((1.0, 0, MINE), (1.1, 0, TAP))
    judge = run(notes, step(0, 1.04))  # 0.04 from the mine, 0.06 from the tap
    assert kinds(judge) == [(0, J.MINE_HIT), (1, J.MISS)], "the mine takes the press; the tap is not judged"
    judge = run(notes, step(0, 1.06))  # now nearer the tap: the tap takes it and the mine is left alone
    assert kinds(judge) == [(1, J.W2)]


def test_stepmania_50_mines_only_go_off_under_a_held_panel() -> None:
    """With ``mines_on_press`` off (StepMania 5.0's ``REQUIRE_STEP_ON_MINES == !bHeld``), a fresh press
    next to a mine sets nothing off and still goes to the mine: it shields the tap behind it."""
    notes = track((1.0, 0, MINE), (1.1, 0, TAP))
    assert kinds(run(notes, step(0, 1.04), mines_on_press=False)) == [(1, J.MISS)]
    held = run(notes, [PanelEvent(0, 0, True, 0.6), PanelEvent(0, 0, False, 1.05)], mines_on_press=False)
    assert kinds(held)[0] == (0, J.MINE_HIT), "a panel held as the mine passes sets it off in every preset"


def test_a_press_near_a_lift_judges_nothing() -> None:
    notes = track((1.0, 1, LIFT), (1.05, 1, TAP))
    judge = run(notes, [PanelEvent(0, 1, True, 1.02)])  # nearest is the lift, which only a release takes
    assert kinds(judge) == [(0, J.MISS), (1, J.MISS)]


def test_an_unjudged_note_keeps_taking_presses_until_it_is_missed() -> None:
    """A note not hit within W5 stays the nearest candidate until the widest window passes: a press
    0.22 s after it (and 0.23 s before the next) goes to it and judges nothing."""
    notes = track((1.0, 3, TAP), (1.45, 3, TAP))
    judge = run(notes, step(3, 1.22))
    assert kinds(judge) == [(0, J.MISS), (1, J.MISS)]
    assert judge.events[0].t == pytest.approx(1.5) and judge.events[1].t == pytest.approx(1.95)


@pytest.mark.parametrize(("name", "largest"), [("stepmania", 0.5), ("itg", 0.3515), ("fa+", 0.3515)])
def test_a_note_is_missed_past_the_widest_window_of_its_preset(name: str, largest: float) -> None:
    windows = judge_preset(name).windows(1.0)
    assert windows.largest == pytest.approx(largest)  # the roll window (+1.5 ms in ITG and FA+)
    judge = Judge(track((1.0, 0, TAP)), windows)
    assert judge.advance(1.0 + largest) == []
    (ev,) = judge.advance(1.0 + largest + 1e-6)
    assert ev.judgment == J.MISS and ev.t == pytest.approx(1.0 + largest)
    assert judge_preset(name).windows(2.0).largest == pytest.approx(2 * largest - (0.0015 if name != "stepmania"
                                                                                   else 0.0))


def test_fa_plus_has_no_way_off() -> None:
    fa = judge_preset("fa+").windows(1.0)
    assert fa.taps == pytest.approx((0.015, 0.023, 0.0445, 0.1035, 0.1365))
    judge = run(track((1.0, 0, TAP)), step(0, 1.15), fa)  # ITG's Way Off (<= 181.5 ms) is nothing in FA+
    assert kinds(judge) == [(0, J.MISS)]
    assert kinds(run(track((1.0, 0, TAP)), step(0, 1.15), judge_preset("itg").windows(1.0))) == [(0, J.W5)]


def test_a_jumps_arrows_vanish_together_by_the_rows_judgment() -> None:
    notes = track((1.0, 0, TAP), (1.0, 3, TAP))
    judge = Judge(notes, SM)
    judge.process(PanelEvent(0, 0, True, 1.0))
    assert not judge.vanished.any(), "half a jump: the row is not complete, nothing hides yet"
    judge.process(PanelEvent(0, 3, True, 1.01))
    assert judge.vanished.all()
    late = run(notes, [PanelEvent(0, 0, True, 1.0), PanelEvent(0, 3, True, 1.1)])  # the last hit is a W4
    assert not late.vanished.any(), "a W4 row keeps both arrows scrolling, the W1 too"
