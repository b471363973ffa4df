"""Timing windows and the judge: windows, edges, jumps, holds, rolls, mines, lifts, fakes, frame rate."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from game.chart.notes import NoteTrack
from game.input.events import PanelEvent
from game.play.judge import Judge, JudgmentEvent
from game.play.windows import Judgment, TimingWindows, judge_scale
from tests.unit.tracks import FAKE, HOLD, LIFT, MINE, ROLL, TAP, track

SM = TimingWindows.stepmania()
J = Judgment




def press(panel: int, t: float) -> PanelEvent:
    return PanelEvent(0, panel, True, t)


def release(panel: int, t: float) -> PanelEvent:
    return PanelEvent(0, panel, False, t)


def run(notes: NoteTrack, events: list[PanelEvent], end: float = 100.0, windows: TimingWindows = SM) -> Judge:
    judge = Judge(notes, windows)
    for e in events:
        judge.process(e)
    judge.advance(end)
    return judge


def kinds(judge: Judge) -> list[tuple[int, Judgment]]:
    return [(e.note_index, e.judgment) for e in judge.events]


# ---- windows ------------------------------------------------------------------------------------


def test_stepmania_preset() -> None:
    assert SM.taps == pytest.approx((0.0225, 0.045, 0.090, 0.135, 0.180))
    assert (SM.mine, SM.hold, SM.roll) == pytest.approx((0.090, 0.250, 0.500))


def test_itg_preset_adds_one_and_a_half_ms() -> None:
    itg = TimingWindows.itg()
    assert itg.taps == pytest.approx((0.023, 0.0445, 0.1035, 0.1365, 0.1815))
    assert (itg.mine, itg.hold, itg.roll) == pytest.approx((0.0715, 0.3215, 0.3515))


def test_scale_multiplies_before_add() -> None:
    hard = TimingWindows.stepmania(judge_scale(8))
    assert hard.w1 == pytest.approx(0.0225 * 0.33)
    assert TimingWindows.itg(0.5).w5 == pytest.approx(0.090 + 0.0015)
    assert judge_scale(4) == 1.0
    with pytest.raises(ValueError, match="judge difficulty"):
        judge_scale(9)


def test_invalid_windows_rejected() -> None:
    with pytest.raises(ValueError, match="widen"):
        TimingWindows(0.05, 0.04, 0.09, 0.135, 0.18, 0.09, 0.25, 0.5)
    with pytest.raises(ValueError, match="positive"):
        TimingWindows.stepmania(scale=0.0)


@pytest.mark.parametrize("windows", [TimingWindows.stepmania(), TimingWindows.itg(),
                                     TimingWindows.stepmania(1.5), TimingWindows.itg(0.66)])
def test_classify_edges_are_inclusive(windows: TimingWindows) -> None:
    for judgment, w in zip((J.W1, J.W2, J.W3, J.W4, J.W5), windows.taps, strict=True):
        assert windows.classify(w) == judgment
        assert windows.classify(w + 1e-6) == (None if judgment == J.W5 else Judgment(judgment + 1))
    assert windows.classify(0.0) == J.W1


# ---- taps ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("windows", [TimingWindows.stepmania(), TimingWindows.itg()])
@pytest.mark.parametrize("sign", [-1.0, 1.0])
def test_press_at_every_window_edge(windows: TimingWindows, sign: float) -> None:
    for judgment, w in zip((J.W1, J.W2, J.W3, J.W4, J.W5), windows.taps, strict=True):
        judge = run(track((2.0, 1, TAP)), [press(1, 2.0 + sign * w)], windows=windows)
        assert kinds(judge) == [(0, judgment)]
        assert judge.offset[0] == pytest.approx(sign * w)


def test_press_just_outside_w5_judges_nothing_and_the_miss_comes_past_the_largest_window() -> None:
    """StepMania declares the miss once the note is past its widest window (the roll's 0.5 s), not at W5."""
    assert SM.largest == pytest.approx(0.5)
    judge = run(track((2.0, 0, TAP)), [press(0, 2.0 + SM.w5 + 1e-6)])
    assert judge.events == [JudgmentEvent(pytest.approx(2.5), 0, J.MISS, None)]
    judge = run(track((2.0, 0, TAP)), [press(0, 2.0 - SM.w5 - 1e-6)])
    assert kinds(judge) == [(0, J.MISS)]


def test_miss_is_timed_at_deadline_not_at_now() -> None:
    judge = Judge(track((1.0, 0, TAP)), SM)
    assert judge.advance(1.0 + SM.largest) == []  # at the edge the note is still there
    (ev,) = judge.advance(50.0)
    assert ev.judgment == J.MISS and ev.t == pytest.approx(1.5)
    assert judge.judgment[0] == J.MISS and math.isnan(judge.offset[0])


def test_press_on_wrong_panel_does_nothing() -> None:
    judge = run(track((1.0, 0, TAP)), [press(3, 1.0)])
    assert kinds(judge) == [(0, J.MISS)]


def test_jump_needs_both_panels() -> None:
    notes = track((1.0, 0, TAP), (1.0, 3, TAP))
    both = run(notes, [press(0, 1.0), press(3, 1.01)])
    assert sorted(kinds(both)) == [(0, J.W1), (1, J.W1)]
    one = run(notes, [press(0, 1.0)])
    assert kinds(one) == [(0, J.W1), (1, J.MISS)]


def test_press_takes_nearest_unjudged_note() -> None:
    notes = track((1.0, 2, TAP), (1.1, 2, TAP))
    judge = run(notes, [press(2, 1.09)])  # skipped the first note, aimed at the second
    assert kinds(judge) == [(1, J.W1), (0, J.MISS)]
    judge = run(notes, [press(2, 1.04)])
    assert kinds(judge)[0] == (0, J.W2)


def test_equidistant_press_takes_the_later_note() -> None:
    """Player::GetClosestNote: a tie goes to the next note, not the previous one."""
    judge = run(track((1.0, 2, TAP), (1.25, 2, TAP)), [press(2, 1.125)])
    assert kinds(judge)[0] == (1, J.W4)


def test_double_press_does_not_steal_far_note() -> None:
    notes = track((1.0, 1, TAP), (1.3, 1, TAP))
    events = [press(1, 1.0), release(1, 1.02), press(1, 1.03), release(1, 1.05), press(1, 1.3)]
    judge = run(notes, events)
    assert kinds(judge) == [(0, J.W1), (1, J.W1)]


def test_double_press_within_w5_of_next_note_judges_it() -> None:
    """Documented SM behaviour: a stray press within W5 of the next note takes it."""
    notes = track((1.0, 1, TAP), (1.15, 1, TAP))
    judge = run(notes, [press(1, 1.0), release(1, 1.01), press(1, 1.02)])
    assert kinds(judge) == [(0, J.W1), (1, J.W4)]


def test_vanish_rule() -> None:
    notes = track((1.0, 0, TAP), (2.0, 0, TAP), (3.0, 0, TAP), (4.0, 0, TAP))
    judge = run(notes, [press(0, 1.0), press(0, 2.08), press(0, 3.1), press(0, 4.17)])
    assert [Judgment(j) for j in judge.judgment] == [J.W1, J.W3, J.W4, J.W5]
    assert judge.vanished.tolist() == [True, True, False, False]
    lenient = Judge(notes, SM, vanish_worst=J.W5)
    lenient.process(press(0, 4.17))
    assert lenient.vanished[3]


def test_fakes_are_never_judged() -> None:
    judge = run(track((1.0, 0, FAKE), (2.0, 0, TAP)), [press(0, 1.0), release(0, 1.1), press(0, 2.0)])
    assert kinds(judge) == [(1, J.W1)]
    assert judge.judgment[0] == 0 and not judge.vanished[0]


def test_lift_judged_on_release_only() -> None:
    notes = track((1.0, 0, LIFT))
    judge = run(notes, [press(0, 0.5), release(0, 1.03)])
    assert kinds(judge) == [(0, J.W2)]
    judge = run(notes, [press(0, 1.0)])  # a press never hits a lift
    assert kinds(judge) == [(0, J.MISS)]


def test_late_event_is_clamped_to_clock() -> None:
    judge = Judge(track((1.0, 0, TAP)), SM)
    judge.advance(1.05)
    (ev,) = judge.process(press(0, 1.0))  # stamped before the last advance
    assert ev.t == 1.05 and ev.judgment == J.W3


def test_bad_input_rejected() -> None:
    judge = Judge(track((1.0, 0, TAP)), SM)
    with pytest.raises(ValueError, match="panel"):
        judge.process(press(4, 1.0))
    with pytest.raises(ValueError, match="finite time"):
        judge.process(press(0, math.nan))
    bad = track((1.0, 0, TAP), (2.0, 1, TAP))
    unsorted = NoteTrack(bad.time[::-1].copy(), bad.beat, bad.end_time, bad.end_beat, bad.panel, bad.kind,
                         bad.row)
    with pytest.raises(ValueError, match="not sorted"):
        Judge(unsorted, SM)


# ---- holds and rolls ----------------------------------------------------------------------------


def test_hold_held_to_end_is_ok_at_its_end() -> None:
    judge = run(track((1.0, 0, HOLD, 2.0)), [press(0, 1.0), release(0, 2.5)])
    assert judge.events[1] == JudgmentEvent(2.0, 0, J.HOLD_OK, None)
    assert judge.hold_result[0] == J.HOLD_OK and judge.vanished[0]


def test_hold_let_go_is_ng_at_release_plus_window() -> None:
    judge = run(track((1.0, 0, HOLD, 3.0)), [press(0, 1.0), release(0, 1.5)])
    assert kinds(judge) == [(0, J.W1), (0, J.HOLD_NG)]
    assert judge.events[1].t == pytest.approx(1.5 + SM.hold)
    assert not judge.vanished[0]


def test_hold_repressed_within_window_survives() -> None:
    events = [press(0, 1.0), release(0, 1.5), press(0, 1.5 + SM.hold), release(0, 3.0)]
    judge = run(track((1.0, 0, HOLD, 3.0)), events)
    assert kinds(judge) == [(0, J.W1), (0, J.HOLD_OK)]


def test_hold_released_just_before_end_is_ok() -> None:
    judge = run(track((1.0, 0, HOLD, 2.0)), [press(0, 1.0), release(0, 2.0 - SM.hold)])
    assert kinds(judge) == [(0, J.W1), (0, J.HOLD_OK)]
    judge = run(track((1.0, 0, HOLD, 2.0)), [press(0, 1.0), release(0, 2.0 - SM.hold - 0.01)])
    assert kinds(judge)[1] == (0, J.HOLD_NG)


def test_missed_hold_head_is_a_missed_hold_judged_at_the_tail() -> None:
    judge = run(track((1.0, 0, HOLD, 2.0)), [press(0, 1.5)])
    assert kinds(judge) == [(0, J.MISS), (0, J.HOLD_MISSED)]
    assert judge.events[0].t == pytest.approx(1.5) and judge.events[1].t == 2.0
    assert judge.hold_result[0] == J.HOLD_MISSED
    short = run(track((1.0, 0, HOLD, 1.2)), [])  # the tail passes before the miss: judged with the miss
    assert kinds(short) == [(0, J.MISS), (0, J.HOLD_MISSED)]
    assert short.events[1].t == short.events[0].t == pytest.approx(1.5)


def test_active_holds_expose_life() -> None:
    judge = Judge(track((1.0, 0, HOLD, 3.0)), SM)
    judge.process(press(0, 1.0))
    (h,) = judge.active_holds(1.2)
    assert (h.note_index, h.panel, h.kind, h.held, h.life) == (0, 0, HOLD, True, 1.0)
    judge.process(release(0, 1.5))
    (h,) = judge.active_holds(1.5 + SM.hold / 2)
    assert not h.held and h.life == pytest.approx(0.5)
    judge.advance(2.0)
    assert judge.active_holds(2.0) == []


def test_roll_needs_retaps() -> None:
    notes = track((1.0, 2, ROLL, 2.5))
    taps = [e for k in range(1, 6) for e in (press(2, 1.0 + 0.3 * k), release(2, 1.05 + 0.3 * k))]
    ok = run(notes, [press(2, 1.0), release(2, 1.05), *taps])
    assert kinds(ok) == [(0, J.W1), (0, J.HOLD_OK)]
    held = run(notes, [press(2, 1.0), release(2, 2.6)])  # holding is not tapping
    assert kinds(held)[1] == (0, J.HOLD_NG)
    assert held.events[1].t == pytest.approx(1.0 + SM.roll)


def test_roll_gap_longer_than_window_drops() -> None:
    notes = track((1.0, 2, ROLL, 3.0))
    judge = run(notes, [press(2, 1.0), release(2, 1.1), press(2, 1.4), release(2, 1.5), press(2, 2.0)])
    assert kinds(judge)[1] == (0, J.HOLD_NG)
    assert judge.events[1].t == pytest.approx(1.4 + SM.roll)


# ---- mines --------------------------------------------------------------------------------------


def test_mine_hit_when_panel_held_across() -> None:
    judge = run(track((1.0, 1, MINE)), [press(1, 0.5)])
    assert judge.events == [JudgmentEvent(1.0, 0, J.MINE_HIT, None)]
    assert judge.vanished[0]


def test_mine_hit_by_press_within_window() -> None:
    for t in (1.0 - SM.mine, 1.0 + SM.mine):
        judge = run(track((1.0, 1, MINE)), [press(1, t), release(1, t + 0.001)])
        assert judge.events == [JudgmentEvent(t, 0, J.MINE_HIT, None)]


def test_mine_avoided() -> None:
    notes = track((1.0, 1, MINE))
    assert run(notes, [press(1, 0.5), release(1, 1.0)]).events == []  # released exactly at the mine
    assert run(notes, [press(1, 1.0 + SM.mine + 1e-6)]).events == []
    assert run(notes, [press(0, 1.0)]).events == []


# ---- frame-rate independence --------------------------------------------------------------------


def _feed_with_schedule(
    notes: NoteTrack, events: list[PanelEvent], schedule: list[float], reference: Judge | None = None
) -> Judge:
    """Feed events the way the game loop does: at each frame, events up to now, then advance(now).

    With a ``reference`` (the same events fed without frames), check after every frame
    that what is judged so far is exactly the reference's history up to ``now``.
    """
    judge = Judge(notes, SM)
    k = 0
    for now in schedule:
        while k < len(events) and events[k].t <= now:
            judge.process(events[k])
            k += 1
        judge.advance(now)
        if reference is not None:
            so_far = judge.events
            assert so_far == reference.events[: len(so_far)]
            assert all(e.t <= now for e in so_far)
            assert all(e.t >= now for e in reference.events[len(so_far):])
    for e in events[k:]:
        judge.process(e)
    judge.advance(100.0)
    return judge


def _same(a: Judge, b: Judge) -> None:
    assert a.events == b.events
    for name in ("judgment", "hold_result", "vanished"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(a.offset, b.offset)  # NaNs compare equal here


note_st = st.tuples(
    st.integers(0, 60).map(lambda k: k * 0.05),
    st.integers(0, 3),
    st.sampled_from([TAP, TAP, TAP, HOLD, ROLL, MINE, LIFT, FAKE]),
    st.integers(1, 12).map(lambda k: k * 0.1),
)


@st.composite
def chart_and_events(draw: st.DrawFn) -> tuple[NoteTrack, list[PanelEvent]]:
    raw = draw(st.lists(note_st, min_size=1, max_size=25, unique_by=lambda n: (n[0], n[1])))
    notes = track(*[(t, p, k, t + d if k in (HOLD, ROLL) else t) for t, p, k, d in raw])
    events = []
    for i in range(len(notes)):  # most notes get a step near them: press, then release a bit later
        if draw(st.integers(0, 4)):
            down = float(notes.time[i]) + draw(st.floats(-0.25, 0.25))
            up = down + draw(st.floats(0.01, 1.5))
            panel = int(notes.panel[i])
            events += [PanelEvent(0, panel, True, down), PanelEvent(0, panel, False, up)]
    extra = draw(st.lists(st.tuples(st.integers(0, 3), st.booleans(), st.floats(0.0, 4.0)), max_size=15))
    events += [PanelEvent(0, p, pressed, t) for p, pressed, t in extra]
    events.sort(key=lambda e: e.t)
    return notes, events


@settings(max_examples=150, deadline=None)
@given(chart_and_events(), st.lists(st.floats(-0.5, 5.0), max_size=40))
def test_result_does_not_depend_on_advance_schedule(case: tuple, schedule: list[float]) -> None:
    notes, events = case
    reference = _feed_with_schedule(notes, events, [])
    _same(_feed_with_schedule(notes, events, sorted(schedule), reference), reference)


def test_30_and_240_fps_agree() -> None:
    notes = track((0.5, 0, TAP), (0.5, 3, TAP), (0.8, 1, HOLD, 1.6), (1.0, 2, MINE), (1.2, 2, ROLL, 2.2),
                  (1.3, 0, LIFT), (1.9, 3, TAP), (2.4, 0, TAP), (2.4, 1, MINE))
    events = [press(0, 0.49), press(3, 0.53), press(1, 0.82), press(2, 0.95), release(2, 0.97),
              release(0, 1.31), press(2, 1.21), release(2, 1.25), press(2, 1.6), release(2, 1.62),
              release(1, 1.2), press(3, 2.05), press(1, 2.3)]
    events.sort(key=lambda e: e.t)
    reference = _feed_with_schedule(notes, events, [])
    slow = _feed_with_schedule(notes, events, [k / 30 for k in range(100)], reference)
    fast = _feed_with_schedule(notes, events, [k / 240 for k in range(800)], reference)
    _same(slow, reference)
    _same(fast, reference)
    assert {(2, J.HOLD_NG), (3, J.MINE_HIT), (4, J.HOLD_NG), (8, J.MINE_HIT)} <= set(kinds(slow))


def test_short_hold_hit_after_its_tail_completes_at_the_press() -> None:
    judge = run(track((1.0, 0, HOLD, 1.05)), [press(0, 1.1)])
    assert judge.events[0].judgment == J.W4
    assert judge.events[1] == JudgmentEvent(1.1, 0, J.HOLD_OK, None)
