"""A simple stepper: where one player's feet are at any time while dancing a chart (GL-free).

Until the virtual dancer (``game.dancer``) can be asked for its feet, this drives the synthetic rig:
every judged note head becomes a touchdown of one foot at the note's time (left panel: left foot,
right panel: right foot, down/up: the foot that did not step last, a panel already under a foot: that
foot again; jumps put the leftmost panel under the left foot). Between touchdowns a foot rests on its
panel, then flies a sine arc to the next one. Anything with ``feet_at(t) -> (2, 3)`` (sole centres in
the mat frame) can take its place.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from game.chart.notes import NoteKind, NoteTrack
from game.input.tracker.interface import FEET
from game.input.tracker.mat import PANEL_CENTERS

STANCE = np.array([[-0.08, 0.0], [0.08, 0.0]])  # feet on the centre cell before the first step
SWING_MAX_S = 0.30  # longest flight between panels
SWING_SHARE = 0.8  # share of the free time between two touchdowns a flight may take
ARC_HEIGHT = 0.10  # top of a flight (m)
_HEADS = (NoteKind.TAP, NoteKind.HOLD, NoteKind.ROLL)


class FeetPath(Protocol):
    """Anything that says where a player's two soles are at song time ``t`` (mat frame, metres)."""

    def feet_at(self, t: float) -> np.ndarray: ...


@dataclass(frozen=True)
class Touchdown:
    """One foot landing on ``panel`` at ``t`` and staying down at least until ``until``."""

    t: float
    panel: int
    until: float


class ChartSteps:
    """The feet of a dancer stepping every note head of ``notes`` in ``[start, end]``."""

    def __init__(self, notes: NoteTrack, start: float = -np.inf, end: float = np.inf) -> None:
        chosen = notes.mask(*_HEADS) & (notes.time >= start) & (notes.time <= end)
        self.touchdowns: list[list[Touchdown]] = [[], []]
        on_panel: dict[int, int] = {}  # panel -> the foot standing on it
        last = 1
        for row in np.unique(notes.row[chosen]):
            idx = np.flatnonzero(chosen & (notes.row == row))
            panels = sorted({int(notes.panel[i]) for i in idx}, key=lambda p: (PANEL_CENTERS[p][0], p))[:FEET]
            t = float(notes.time[idx[0]])
            feet = [0, 1] if len(panels) == 2 else [self._foot_for(panels[0], on_panel, last)]
            for foot, panel in zip(feet, panels, strict=True):
                until = float(max(notes.end_time[i] for i in idx if notes.panel[i] == panel))
                on_panel = {p: f for p, f in on_panel.items() if f != foot}
                on_panel[panel] = foot
                self.touchdowns[foot].append(Touchdown(t, panel, until))
                last = foot

    @staticmethod
    def _foot_for(panel: int, on_panel: dict[int, int], last: int) -> int:
        if panel in on_panel:
            return on_panel[panel]
        return {0: 0, 3: 1}.get(panel, 1 - last)

    def note_times(self) -> list[tuple[float, int]]:
        """Every (time, panel) touchdown, in time order: the presses a perfect tracker reports."""
        return sorted((d.t, d.panel) for steps in self.touchdowns for d in steps)

    def feet_at(self, t: float) -> np.ndarray:
        """Both soles' centres (2, 3) at song time ``t``."""
        return np.array([self._foot_at(foot, t) for foot in range(FEET)])

    def _foot_at(self, foot: int, t: float) -> np.ndarray:
        steps = self.touchdowns[foot]
        where, rest_until = STANCE[foot], -np.inf
        for step in steps:
            target = PANEL_CENTERS[step.panel]
            if t < step.t:
                swing = min(SWING_MAX_S, SWING_SHARE * (step.t - rest_until))
                s = 1.0 - (step.t - t) / swing
                if s <= 0.0:
                    break
                xy = where + (target - where) * (3 * s * s - 2 * s * s * s)  # smoothstep
                return np.array([*xy, ARC_HEIGHT * np.sin(np.pi * s)])
            where, rest_until = target, step.until
        return np.array([*where, 0.0])
