"""The panel mapper (hysteresis, debouncing, interpolated touchdown) and the keyboard foot simulation."""

from __future__ import annotations

import random

import numpy as np
import pytest

from game.input.events import PanelEvent
from game.input.keyboard import KeyBindings, KeyboardSource, key_code
from game.input.tracker.interface import FeetFrame, FeetToPanels, MapperParams
from game.input.tracker.keyboard_sim import KeyboardFeet, keyboard_feet_source
from game.input.tracker.mat import PANEL_CENTERS, panel_at

FPS = 60.0


class ScriptedFeet:
    """A FootTracker over a fixed list of frames."""

    players = 1

    def __init__(self, frames: list[FeetFrame]) -> None:
        self._frames = frames

    def frames(self, now: float) -> list[FeetFrame]:
        out = [f for f in self._frames if f.t <= now]
        self._frames = self._frames[len(out):]
        return out


def one_foot(heights, panel: int = 1, t0: float = 0.0, xy=None) -> list[FeetFrame]:
    """Frames at FPS of player 0's left foot at ``heights`` over ``panel``; the right foot off the mat."""
    xy = PANEL_CENTERS[panel] if xy is None else xy
    frames = []
    for i, z in enumerate(heights):
        pos = np.array([[[xy[0], xy[1], z], [2.0, 2.0, 0.5]]])
        frames.append(FeetFrame(t0 + i / FPS, pos, pos[..., 2] < 0.02))
    return frames


def events_of(frames: list[FeetFrame], params: MapperParams | None = None) -> list[PanelEvent]:
    mapper = FeetToPanels(ScriptedFeet(frames), params)
    return mapper.poll(1e9)


def test_panel_layout_is_the_ddr_cross():
    assert [panel_at(x, y) for x, y in PANEL_CENTERS] == [0, 1, 2, 3]
    assert panel_at(0.0, 0.0) is None and panel_at(0.3, 0.3) is None and panel_at(0.0, 0.6) is None
    assert panel_at(-0.44, 0.1) == 0 and panel_at(0.1, -0.16) == 1


def test_touchdown_and_liftoff_are_interpolated_between_frames():
    # the sole moves at 1 m/s, touches down at t = 0.1 + 0.4 frame and lifts off at t = 0.5 + 0.7 frame
    t = np.arange(60) / FPS
    down_at, up_at = 0.1 + 0.4 / FPS, 0.5 + 0.7 / FPS
    z = np.clip(np.maximum(down_at - t, t - up_at), 0.0, None) * 1.0
    events = events_of(one_foot(z))
    assert [(e.panel, e.pressed) for e in events] == [(1, True), (1, False)]
    assert events[0].t == pytest.approx(down_at, abs=1e-4)
    assert events[1].t == pytest.approx(up_at, abs=1e-4)


def test_hysteresis_ignores_wobble_between_the_thresholds():
    params = MapperParams()
    wobble = [params.press_z * 0.5, params.release_z * 0.95, params.press_z * 1.2, params.release_z * 0.9]
    z = [0.1, 0.05, 0.0, *wobble * 5, 0.0, 0.1, 0.1, 0.1]
    events = events_of(one_foot(z))
    assert [e.pressed for e in events] == [True, False]


def test_debounce_drops_a_bounce_shorter_than_the_window():
    bounce = [0.1, 0.05, 0.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0]  # one frame (17 ms) up
    assert [e.pressed for e in events_of(one_foot(bounce))] == [True]
    assert [e.pressed for e in events_of(one_foot(bounce), MapperParams(debounce_s=0.0))] == [
        True, False, True]
    lifted = [0.1, 0.05, 0.0, 0.0, 0.0, 0.05, 0.1, 0.1, 0.1, 0.1]  # up for good
    assert [e.pressed for e in events_of(one_foot(lifted))] == [True, False]


def test_a_lost_foot_keeps_its_state_and_a_sliding_foot_changes_panel():
    frames = one_foot([0.1, 0.0, 0.0, np.nan, np.nan, 0.0, 0.0])
    assert [e.pressed for e in events_of(frames)] == [True]
    slide = one_foot([0.1, 0.0, 0.0, 0.0], panel=1) + one_foot([0.0] * 4, panel=0, t0=4 / FPS)
    assert [(e.panel, e.pressed) for e in events_of(slide)] == [(1, True), (1, False), (0, True)]


def test_two_feet_on_one_panel_press_it_once():
    frames = []
    x, y = PANEL_CENTERS[2]
    heights = [(0.1, 0.1), (0.0, 0.1), (0.0, 0.0), (0.1, 0.0), (0.1, 0.0), (0.1, 0.1)]  # a, both, b
    for i, (za, zb) in enumerate(heights):
        pos = np.array([[[x - 0.05, y, za], [x + 0.05, y, zb]]])
        frames += [FeetFrame(i * 0.1, pos, pos[..., 2] == 0)]
    events = events_of(frames)
    assert [(e.panel, e.pressed) for e in events] == [(2, True), (2, False)]
    assert [e.t for e in events] == pytest.approx([0.1, 0.4])


def feed_both(sequence, debounce: bool) -> tuple[list[PanelEvent], list[PanelEvent]]:
    """Feed (key, pressed, t) to KeyboardSource and to the simulated feet; poll both at 60 Hz."""
    keyboard = KeyboardSource()
    feet = KeyboardFeet()
    mapper = FeetToPanels(feet) if debounce else keyboard_feet_source()[1]
    if not debounce:
        feet = mapper.tracker
    expected, got = [], []
    pending = list(sequence)
    end = sequence[-1][2] + 0.2
    for frame in range(int(end * FPS) + 1):
        now = frame / FPS
        while pending and pending[0][2] <= now:
            key, pressed, t = pending.pop(0)
            keyboard.feed(key, pressed, t)
            feet.feed(key, pressed, t)
        expected += keyboard.poll(now)
        got += mapper.poll(now)
    return expected, got + mapper.poll(end + 1.0)


def random_sequence(seed: int, min_hold: float) -> list[tuple[int, bool, float]]:
    """Random presses of both players' keys, at most two panels held per player at any time, each
    panel held and left up at least ``min_hold``."""
    rng = random.Random(seed)
    names = (("left", "down", "up", "right"), ("kp4", "kp2", "kp8", "kp6"))
    held: dict[int, dict[int, float]] = {0: {}, 1: {}}
    released: dict[tuple[int, int], float] = {}
    out, t = [], 0.0
    for _ in range(200):
        t += rng.choice([0.0, 0.004, 0.03, 0.1, 0.25])
        player, panel = rng.randrange(2), rng.randrange(4)
        code = key_code(names[player][panel])
        if panel in held[player]:
            if t - held[player][panel] >= min_hold:
                out.append((code, False, t))
                del held[player][panel]
                released[player, panel] = t
        elif len(held[player]) < 2 and t - released.get((player, panel), -1.0) >= min_hold:
            out.append((code, True, t))
            held[player][panel] = t
    return out


@pytest.mark.parametrize("seed", range(5))
def test_keyboard_simulation_gives_the_keyboard_events(seed):
    expected, got = feed_both(random_sequence(seed, min_hold=0.0), debounce=False)
    assert len(expected) > 50
    assert got == expected


def test_keyboard_simulation_through_the_debouncing_mapper_gives_the_keyboard_events():
    expected, got = feed_both(random_sequence(7, min_hold=0.05), debounce=True)
    assert len(expected) > 50

    def key(e: PanelEvent) -> tuple:  # events at one time may come in another order
        return round(e.t, 9), e.player, e.panel, e.pressed

    assert sorted(got, key=key) == sorted(expected, key=key)


def test_keyboard_simulation_uses_the_dancers_feet():
    feet = KeyboardFeet(KeyBindings.default(), players=1)
    feet.feed(key_code("left"), True, 0.0)
    feet.feed(key_code("right"), True, 0.1)
    frame = feet.frames(0.2)[-1]
    assert frame.position[0, 0, :2] == pytest.approx(PANEL_CENTERS[0])  # left foot on the left panel
    assert frame.position[0, 1, :2] == pytest.approx(PANEL_CENTERS[3])
    feet.feed(key_code("left"), False, 0.3)
    feet.feed(key_code("up"), True, 0.4)  # the free (left) foot takes the up panel
    frame = feet.frames(0.5)[-1]
    assert frame.position[0, 0] == pytest.approx([*PANEL_CENTERS[2], 0.0])
    assert frame.down.tolist() == [[True, True]]
