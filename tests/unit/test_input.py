"""Keyboard bindings and source, and the autoplay source (checked against the real judge)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pygame.constants as pc
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from game.chart.notes import NoteTrack
from game.input import (
    AutoplaySource,
    BindingError,
    KeyBindings,
    KeyboardSource,
    PanelEvent,
    key_code,
    key_name,
)
from game.play.judge import Judge
from game.play.windows import Judgment, TimingWindows
from tests.unit.tracks import FAKE, HOLD, LIFT, MINE, ROLL, TAP, track


def down_intervals(events: list[PanelEvent], player: int = 0, panel: int = 0) -> list[tuple[float, float]]:
    """The (press, release) pairs of one panel, checking presses and releases alternate."""
    out, start = [], None
    for e in events:
        if (e.player, e.panel) != (player, panel):
            continue
        assert e.pressed == (start is None), f"press/release out of turn at {e}"
        if e.pressed:
            start = e.t
        else:
            out.append((start, e.t))
            start = None
    assert start is None, "panel left down at the end"
    return out


def is_down(intervals: list[tuple[float, float]], t: float) -> bool:
    return any(a <= t < b for a, b in intervals)


# ---- keyboard bindings -----------------------------------------------------------------------


def test_default_bindings() -> None:
    b = KeyBindings.default()
    p1 = (pc.K_LEFT, pc.K_DOWN, pc.K_UP, pc.K_RIGHT)
    p2 = (pc.K_KP4, pc.K_KP2, pc.K_KP8, pc.K_KP6)
    assert [b.lookup(k) for k in p1] == [(0, 0), (0, 1), (0, 2), (0, 3)]
    assert [b.lookup(k) for k in p2] == [(1, 0), (1, 1), (1, 2), (1, 3)]
    assert b.lookup(pc.K_a) is None


def test_bindings_round_trip_through_a_plain_dict() -> None:
    b = KeyBindings.from_dict({"p1": {"left": ["a", "left"], "up": []}, "p2": {"right": "L"}})
    d = b.to_dict()
    assert d["p1"] == {"left": ["a", "left"], "down": "down", "up": [], "right": "right"}
    assert d["p2"]["right"] == "l" and d["p2"]["left"] == "kp4"
    assert KeyBindings.from_dict(d) == b
    assert KeyBindings.from_dict(KeyBindings.default().to_dict()) == KeyBindings.default()
    assert b.lookup(pc.K_UP) is None and b.lookup(pc.K_a) == (0, 0) and b.lookup(pc.K_KP6) is None


@pytest.mark.parametrize(("data", "message"), [
    ({"p3": {}}, "unknown player 'p3'"),
    ({"p1": {"middle": "a"}}, "unknown panel 'middle'"),
    ({"p1": {"left": "nosuchkey"}}, "bindings.p1.left: unknown key name 'nosuchkey'"),
    ({"p1": {"left": 5}}, "bindings.p1.left must be a key name"),
    ({"p1": "left"}, "bindings.p1 must be a table"),
    ({"p1": {"left": "kp4"}}, "key 'kp4' is bound to both"),
])
def test_bad_bindings_name_the_problem(data: dict, message: str) -> None:
    with pytest.raises(BindingError, match=message):
        KeyBindings.from_dict(data)


def test_key_names_invert_key_codes() -> None:
    codes = {getattr(pc, n) for n in dir(pc) if n.startswith("K_") and n != "K_UNKNOWN"}
    for code in codes:
        assert key_code(key_name(code)) == code
    assert key_code("KP_4") == key_code("kp4") == pc.K_KP4
    with pytest.raises(BindingError, match="unknown key name"):
        key_code("hyper")


def test_importing_input_does_not_import_pygame() -> None:
    code = "import sys, game.input; assert 'pygame' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


# ---- keyboard source -------------------------------------------------------------------------


def test_keyboard_source_presses_releases_and_ignores_repeat() -> None:
    src = KeyboardSource()
    assert src.feed(pc.K_LEFT, True, 1.0)
    assert src.feed(pc.K_LEFT, True, 1.1)  # key repeat
    assert not src.feed(pc.K_a, True, 1.15)  # unbound
    src.feed(pc.K_KP8, True, 1.2)
    src.feed(pc.K_LEFT, False, 1.3)
    src.feed(pc.K_LEFT, False, 1.35)  # stray KEYUP
    assert src.poll(0.5) == []
    assert src.poll(1.2) == [PanelEvent(0, 0, True, 1.0), PanelEvent(1, 2, True, 1.2)]
    assert src.is_down(1, 2) and not src.is_down(0, 0)
    assert src.poll(1.2) == []
    assert src.poll(5.0) == [PanelEvent(0, 0, False, 1.3)]


def test_two_keys_on_one_panel_make_one_press() -> None:
    src = KeyboardSource(KeyBindings.from_dict({"p1": {"left": ["left", "a"]}}))
    src.feed(pc.K_LEFT, True, 1.0)
    src.feed(pc.K_a, True, 1.1)
    src.feed(pc.K_LEFT, False, 1.2)
    src.feed(pc.K_a, False, 1.3)
    assert src.poll(2.0) == [PanelEvent(0, 0, True, 1.0), PanelEvent(0, 0, False, 1.3)]


def test_keyboard_times_never_go_backwards_and_release_all() -> None:
    src = KeyboardSource()
    src.feed(pc.K_UP, True, 2.0)
    src.feed(pc.K_DOWN, True, 1.9)  # stamped by a clock that stepped back
    src.release_all(2.5)
    events = src.poll(10.0)
    assert [e.t for e in events] == [2.0, 2.0, 2.5, 2.5]
    assert {(e.panel, e.pressed) for e in events} == {(2, True), (1, True), (1, False), (2, False)}
    assert not src.is_down(0, 2)


# ---- autoplay: the rules ---------------------------------------------------------------------


def test_taps_press_on_time_and_release_before_the_next() -> None:
    ev = AutoplaySource(track((1.0, 0, TAP), (1.03, 0, TAP), (2.0, 0, TAP))).events
    (a1, b1), (a2, b2), (a3, b3) = down_intervals(ev)
    assert (a1, a2, a3) == (1.0, 1.03, 2.0)
    assert b1 < a2 and b2 == pytest.approx(1.08) and b3 == pytest.approx(2.05)


def test_holds_rolls_lifts_and_fakes() -> None:
    notes = track((1.0, 0, HOLD, 3.0), (1.0, 1, ROLL, 2.0), (2.0, 2, LIFT), (1.5, 3, FAKE))
    ev = AutoplaySource(notes).events
    assert down_intervals(ev, panel=0) == [(1.0, 3.0)]
    roll = down_intervals(ev, panel=1)
    presses = [a for a, _ in roll]
    assert presses[0] == 1.0 and np.diff(presses).max() <= 0.5 / 4 + 1e-12 and presses[-1] >= 2.0 - 0.125
    (lift,) = down_intervals(ev, panel=2)
    assert lift[0] < 2.0 and lift[1] == 2.0
    assert down_intervals(ev, panel=3) == []


def test_mines_are_avoided_and_holds_repressed_after_them() -> None:
    notes = track((1.0, 0, TAP), (1.1, 0, MINE), (2.0, 1, HOLD, 4.0), (3.0, 1, MINE), (5.0, 2, LIFT),
                  (4.9, 2, MINE))
    ev = AutoplaySource(notes, mine_window_s=0.09).events
    for m, panel in ((1.1, 0), (3.0, 1), (4.9, 2)):
        iv = down_intervals(ev, panel=panel)
        assert not any(is_down(iv, t) for t in np.linspace(m - 0.09, m + 0.09, 50)), panel
    hold = down_intervals(ev, panel=1)
    assert len(hold) == 2 and hold[0][0] == 2.0 and hold[1][1] == 4.0
    assert down_intervals(ev, panel=2)[-1][1] == 5.0
    judge = Judge(notes, TimingWindows.stepmania())
    for e in ev:
        judge.process(e)
    judge.advance(10.0)
    assert list(judge.judgment[notes.mask(TAP, HOLD, LIFT)]) == [Judgment.W1] * 3
    assert judge.hold_result[notes.mask(HOLD)][0] == Judgment.HOLD_OK
    assert not np.any(judge.judgment == Judgment.MINE_HIT)


def test_lift_right_after_a_tap_keeps_the_panel_down() -> None:
    ev = AutoplaySource(track((1.0, 0, TAP), (1.15, 0, LIFT))).events
    assert down_intervals(ev) == [(1.0, 1.15)]


def test_two_players_and_poll_is_incremental() -> None:
    notes = track(*[(0.25 * i, i % 4, TAP) for i in range(40)])
    src = AutoplaySource(notes, players=(0, 1))
    everything = src.events
    assert len(everything) == 160 and sorted(everything, key=lambda e: e.t) == everything
    got: list[PanelEvent] = []
    rng = np.random.default_rng(1)
    for now in np.sort(rng.uniform(-1, 12, 200)):
        batch = src.poll(float(now))
        assert all(e.t <= now for e in batch)
        got += batch
    assert got == everything
    assert src.poll(100.0) == []


# ---- autoplay against the judge ---------------------------------------------------------------


@st.composite
def charts(draw: st.DrawFn) -> tuple[NoteTrack, NoteTrack]:
    """A random playable chart and the same chart with fakes strewn over it."""
    notes = []
    for panel in range(4):
        t = draw(st.floats(0.0, 1.0))
        last = [(TAP, -9.0), (TAP, -9.0)]  # (kind, end) of the two notes before, on this panel
        for _ in range(draw(st.integers(0, 12))):
            kind = draw(st.sampled_from([TAP, TAP, HOLD, ROLL, MINE, LIFT]))
            # Mines keep clear of notes on their panel (their window plus the judge's reach). Some
            # patterns no one can play perfectly: a head within the reach after two lifts (the press
            # between them would take it), a lift within the reach after two notes (so would the release).
            clear = MINE in (kind, last[1][0]) or (last[0][0], last[1][0]) == (LIFT, LIFT)
            t += draw(st.floats(0.3 if clear else 0.06, 1.0))
            if kind == LIFT:
                t = max(t, last[0][1] + 0.3)
            if kind in (HOLD, ROLL):
                end = t + draw(st.floats(0.1, 1.5))
                notes.append((t, panel, kind, end))
                t = end
            else:
                notes.append((t, panel, kind))
            last = [last[1], (kind, t)]
    n_fakes = draw(st.integers(0, 5))
    fakes = [(draw(st.floats(0.0, 10.0)), draw(st.integers(0, 3)), FAKE) for _ in range(n_fakes)]
    return track(*notes), track(*notes, *fakes)


@pytest.mark.parametrize("windows", [TimingWindows.stepmania(), TimingWindows.itg()], ids=["sm", "itg"])
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pair=charts())
def test_autoplay_is_perfect_for_the_judge(windows: TimingWindows, pair: tuple[NoteTrack, NoteTrack]) -> None:
    notes, with_fakes = pair
    w = {"roll_window_s": windows.roll, "mine_window_s": windows.mine, "reach_s": windows.w5}
    src = AutoplaySource(with_fakes, **w)
    plain = AutoplaySource(notes, **w)
    assert src.events == plain.events  # fakes change nothing
    for panel in range(4):
        down_intervals(src.events, panel=panel)
    judge = Judge(with_fakes, windows)
    for e in src.events:
        judge.process(e)
    judge.advance(1e9)
    judged = with_fakes.mask(TAP, HOLD, ROLL, LIFT)
    assert np.all(judge.judgment[judged] == Judgment.W1)
    assert np.all(judge.offset[judged] == 0.0)
    bodies = with_fakes.mask(HOLD, ROLL)
    assert np.all(judge.hold_result[bodies] == Judgment.HOLD_OK)
    assert not np.any(judge.judgment == Judgment.MINE_HIT)


def test_autoplay_builds_a_long_chart_quickly() -> None:
    import time

    rng = np.random.default_rng(0)
    times = np.cumsum(rng.uniform(0.05, 0.3, 3000))
    notes = track(*[(float(t), int(rng.integers(4)), TAP) for t in times])
    t0 = time.perf_counter()
    src = AutoplaySource(notes, players=(0, 1))
    assert time.perf_counter() - t0 < 1.0
    assert len(src.events) == 4 * len(times)
