"""The foot-tracking interface and the panel mapper that turns tracked feet into panel events.

A :class:`FootTracker` yields :class:`FeetFrame` s: per frame, each player's two feet (0 left, 1 right)
as 3D points in the mat frame of :mod:`game.input.tracker.mat` and a down flag. :class:`FeetToPanels`
is an InputSource over a tracker: a foot presses the panel it stands on, with hysteresis on its height,
debouncing of state changes, and touchdown / lift-off times interpolated between camera frames.
"""

from __future__ import annotations

import bisect
import math
from collections import deque
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np

from game.chart.notes import PANELS
from game.input.events import PanelEvent
from game.input.tracker.mat import panel_at

FEET = 2  # 0 = left foot, 1 = right foot


class FeetFrame(NamedTuple):
    """Every tracked foot at song time ``t``."""

    t: float
    position: np.ndarray  # (players, FEET, 3) float64, mat frame (m); NaN where a foot was not seen
    down: np.ndarray  # (players, FEET) bool: the tracker's own contact estimate (for display)


class FootTracker(Protocol):
    """Anything that yields tracked feet; ``frames(now)`` returns, in time order, every frame with
    ``t <= now`` not returned before."""

    players: int

    def frames(self, now: float) -> list[FeetFrame]: ...


@dataclass(frozen=True)
class MapperParams:
    """Heights (m) and times (s) of the mapper's hysteresis, timing and debouncing."""

    # A quick retap of one panel lifts the dancer's sole only ~3 cm; planted soles read up to ~6 mm high.
    press_z: float = 0.015  # a lifted foot counts as down once its sole is below this height
    release_z: float = 0.025  # a down foot counts as lifted once its sole is above this height
    contact_z: float = 0.008  # a sole below this height is at rest (above the tracker's noise)
    debounce_s: float = 0.030  # a change must last this long to count (0: every change counts)
    history: int = 8  # frames of height history searched for the crossing


class _Sample(NamedTuple):
    t: float
    z: float


@dataclass
class _Foot:
    """The mapper's state of one foot."""

    contact: bool = False
    observed: int | None = None  # the panel held according to the latest frame
    observed_t: float = -math.inf  # when ``observed`` last changed
    committed: int | None = None  # the panel held as far as emitted events go
    left_t: float = -math.inf  # when the foot last left its committed state
    history: deque[_Sample] = field(default_factory=deque)


def _line_to_floor(a: _Sample, b: _Sample) -> float | None:
    """When the line through two samples meets z = 0 (None if it is level)."""
    if b.t == a.t or b.z == a.z:
        return None
    return b.t - b.z * (b.t - a.t) / (b.z - a.z)


def touchdown_time(history: list[_Sample], level: float) -> float:
    """When the sole met the mat (z = 0), the latest sample having just come below the press height.

    The last sample above ``level`` and the one before it give the descent's line, extrapolated to
    z = 0 (the foot moves at a nearly constant speed just before touching down) and clamped to at most
    two frame steps after that sample (a sole already below ``level`` may still be descending).
    """
    airborne = [i for i, s in enumerate(history) if s.z > level]
    if not airborne:
        return history[-1].t
    k = airborne[-1]
    a = history[k]
    late = a.t + 2 * (a.t - history[k - 1].t) if k else history[min(k + 1, len(history) - 1)].t
    t = _line_to_floor(history[k - 1], a) if k and history[k - 1].z > a.z else None
    if t is None:  # no descent to extrapolate: interpolate the bracketing pair
        b = history[k + 1] if k + 1 < len(history) else a
        t = _line_to_floor(a, b) if b.z < a.z else None
    return min(max(a.t if t is None else t, a.t), late)


def liftoff_time(history: list[_Sample], level: float) -> float:
    """When the sole left the mat (z = 0), the latest sample having just gone above the release height.

    The first two samples above ``level`` after the last one at rest give the ascent's line, taken
    back to z = 0 and clamped to at most two frame steps before the first airborne sample.
    """
    resting = [i for i, s in enumerate(history) if s.z <= level]
    if not resting or resting[-1] + 1 >= len(history):
        return history[-1].t
    m = resting[-1]
    a, b = history[m], history[m + 1]
    c = history[m + 2] if m + 2 < len(history) else None
    t = _line_to_floor(b, c) if c is not None and c.z > b.z else None
    if t is None:
        t = _line_to_floor(a, b)
    return min(max(b.t if t is None else t, b.t - 2 * (b.t - a.t)), b.t)


class FeetToPanels:
    """An InputSource: panel events from a :class:`FootTracker`.

    A panel is down while at least one committed foot stands on it. A foot's observed state flips
    with hysteresis (``press_z``/``release_z``); a flip becomes an event only once it has lasted
    ``debounce_s``, and carries the interpolated touchdown or lift-off time. A foot that slides to
    another panel while down moves at the frame time. Frames where a foot is not seen change nothing.
    """

    def __init__(self, tracker: FootTracker, params: MapperParams | None = None) -> None:
        self.tracker = tracker
        self.params = params or MapperParams()
        self._feet = [[_Foot() for _ in range(FEET)] for _ in range(tracker.players)]
        self._counts = np.zeros((tracker.players, PANELS), dtype=np.int32)
        self._pending: list[PanelEvent] = []
        self._last_t = -math.inf
        self.latest: FeetFrame | None = None

    def poll(self, now: float) -> list[PanelEvent]:
        """Every event with ``t <= now`` not returned before, in time order."""
        for frame in self.tracker.frames(now):
            self.feed(frame)
        count = bisect.bisect_right([e.t for e in self._pending], now)
        out, self._pending = self._pending[:count], self._pending[count:]
        if out:
            self._last_t = out[-1].t
        return out

    def feed(self, frame: FeetFrame) -> None:
        """Take one frame (``poll`` does this for the tracker's frames)."""
        self.latest = frame
        ready: list[tuple[int, _Foot]] = []
        for player, feet in enumerate(self._feet):
            for index, foot in enumerate(feet):
                position = frame.position[player, index]
                if np.all(np.isfinite(position)):
                    self._observe(foot, frame.t, position)
                if foot.observed != foot.committed and frame.t - foot.observed_t >= self.params.debounce_s:
                    ready.append((player, foot))
        # in time order; at one time a foot arriving before one leaving, so a shared panel stays down
        ready.sort(key=lambda item: (item[1].observed_t, item[1].observed is None))
        for player, foot in ready:
            for event in self._commit(player, foot):  # kept in time order, never before a returned one
                event = event._replace(t=max(event.t, self._last_t))
                bisect.insort(self._pending, event, key=lambda e: e.t)

    def _observe(self, foot: _Foot, t: float, position: np.ndarray) -> None:
        params = self.params
        z = float(position[2])
        foot.history.append(_Sample(t, z))
        while len(foot.history) > params.history:
            foot.history.popleft()
        change_t = t
        if not foot.contact and z < params.press_z:
            foot.contact = True
            change_t = touchdown_time(list(foot.history), params.contact_z)
        elif foot.contact and z > params.release_z:
            foot.contact = False
            change_t = liftoff_time(list(foot.history), params.contact_z)
        held = panel_at(float(position[0]), float(position[1])) if foot.contact else None
        if held != foot.observed:
            if foot.observed == foot.committed:
                foot.left_t = change_t
            foot.observed = held
            foot.observed_t = change_t

    def _commit(self, player: int, foot: _Foot) -> list[PanelEvent]:
        events = []
        if foot.committed is not None:  # released when the foot left it, even if it then landed quickly
            self._counts[player, foot.committed] -= 1
            if self._counts[player, foot.committed] == 0:
                events.append(PanelEvent(player, foot.committed, False, foot.left_t))
        if foot.observed is not None:
            self._counts[player, foot.observed] += 1
            if self._counts[player, foot.observed] == 1:
                events.append(PanelEvent(player, foot.observed, True, foot.observed_t))
        foot.committed = foot.observed
        return events
