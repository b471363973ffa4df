"""Keyboard simulation of a foot tracker, for play without cameras ("solo").

A panel's key moves the foot a dancer would use onto that panel and puts it down; releasing the key
lifts it. Through :class:`FeetToPanels` (see :func:`keyboard_feet_source`) this gives the same events
as :class:`game.input.keyboard.KeyboardSource` while each player holds at most two panels; a third
held panel takes a foot away from one of the others, as it would on a real mat.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from game.input.keyboard import PLAYERS, Control, KeyBindings
from game.input.tracker.interface import FEET, FeetFrame, FeetToPanels, MapperParams
from game.input.tracker.mat import PANEL_CENTERS

LIFT_HEIGHT = 0.10  # a lifted foot's sole height (m)
STANCE = np.array([[-0.07, 0.0], [0.07, 0.0]])  # feet at rest on the centre cell


@dataclass
class _SimFoot:
    xy: np.ndarray
    z: float = 0.0
    panel: int | None = None  # the panel it holds down (None: lifted, or standing on the centre)
    since: float = -math.inf  # when it last stepped


class KeyboardFeet:
    """A FootTracker driven by key events: ``feed(key, pressed, t)`` as for KeyboardSource.

    Each change emits frames before and after it at its time, so a mapper interpolating between
    frames finds the change exactly at the key's time; ``frames(now)`` adds a frame at ``now``.
    Frame times never decrease: feed a poll's key events before polling it.
    """

    def __init__(self, bindings: KeyBindings | None = None, players: int = PLAYERS) -> None:
        self.bindings = bindings if bindings is not None else KeyBindings.default()
        self.players = players
        self._feet = [[_SimFoot(STANCE[f].copy()) for f in range(FEET)] for _ in range(players)]
        self._last_step = [1] * players  # the foot that stepped last (so the left one starts)
        self._held_keys: dict[tuple[int, int], set[Control]] = {}
        self._queue: deque[FeetFrame] = deque()
        self._last_t = -math.inf

    def feed(self, key: Control, pressed: bool, t: float) -> bool:
        """Take one press (``pressed``) or release of a key or pad control at song time ``t``; True if bound."""
        target = self.bindings.lookup(key)
        if target is None or target[0] >= self.players:
            return False
        held = self._held_keys.setdefault(target, set())
        was_down = bool(held)
        (held.add if pressed else held.discard)(key)
        if bool(held) != was_down:
            t = max(float(t), self._last_t)
            (self._step if held else self._lift)(*target, t)
        return True

    def flush(self, now: float) -> None:
        """Nothing waits here (a ``KeyFeeder``; a debouncer in front of the feet holds changes back)."""

    def release_all(self, t: float) -> None:
        """Lift every foot holding a panel (e.g. when the window loses focus)."""
        for (player, panel), held in sorted(self._held_keys.items()):
            if held:
                held.clear()
                self._lift(player, panel, max(float(t), self._last_t))

    def frames(self, now: float) -> list[FeetFrame]:
        """Queued frames with ``t <= now``, then the current state at ``now``."""
        out: list[FeetFrame] = []
        while self._queue and self._queue[0].t <= now:
            out.append(self._queue.popleft())
        if not self._queue and now > self._last_t:
            self._snapshot(now)
            out.append(self._queue.popleft())
        return out

    def _choose(self, player: int, panel: int) -> int:
        """The foot a dancer would put on ``panel``: its own side's foot, else a free one, alternating."""
        feet = self._feet[player]
        free = [f for f in range(FEET) if feet[f].panel is None]
        side = {0: 0, 3: 1}.get(panel)
        if side is not None:
            return side if side in free or not free else free[0]
        if len(free) == 1:
            return free[0]
        if free:
            return 1 - self._last_step[player]
        return min(range(FEET), key=lambda f: feet[f].since)  # both down: the one down longer moves

    def _step(self, player: int, panel: int, t: float) -> None:
        index = self._choose(player, panel)
        foot = self._feet[player][index]
        self._snapshot(t)
        foot.z = LIFT_HEIGHT
        self._snapshot(t)
        foot.xy = PANEL_CENTERS[panel].copy()
        self._snapshot(t)
        foot.z, foot.panel, foot.since = 0.0, panel, t
        self._last_step[player] = index
        self._snapshot(t)

    def _lift(self, player: int, panel: int, t: float) -> None:
        for foot in self._feet[player]:
            if foot.panel == panel:
                self._snapshot(t)
                foot.z, foot.panel = LIFT_HEIGHT, None
                self._snapshot(t)

    def _snapshot(self, t: float) -> None:
        position = np.array([[[*f.xy, f.z] for f in feet] for feet in self._feet], dtype=np.float64)
        down = np.array([[f.z == 0.0 for f in feet] for feet in self._feet])
        self._last_t = t = max(t, self._last_t)
        self._queue.append(FeetFrame(t, position, down))


def keyboard_feet_source(bindings: KeyBindings | None = None, players: int = PLAYERS
                         ) -> tuple[KeyboardFeet, FeetToPanels]:
    """The keyboard simulation and its mapper (no debouncing: keys do not bounce); feed the first,
    poll the second."""
    feet = KeyboardFeet(bindings, players)
    return feet, FeetToPanels(feet, MapperParams(debounce_s=0.0))
