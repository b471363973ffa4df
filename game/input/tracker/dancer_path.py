"""The virtual dancer as the synthetic rig's performer: its pose and feet in the tracker's mat frame (GL-free).

The dancer frame (``game.dancer.layout``: y up, the dancer faces +z, its left is +x, soles on the mat top at
``GROUND``) maps onto the mat frame (``game.input.tracker.mat``: x to the player's right, y forward, z up,
mat top at z = 0) by a proper rotation and a drop of ``GROUND``: mat (x, y, z) = dancer (-x, z, y - GROUND).
So the dancer faces the screen and the rig's cameras, and the panels keep their order: dancer left (+x) is
the mat's left panel (-x), down (-z) is down (-y), up (+z) is up (+y), right (-x) is right (+x). The mats'
pitches differ (0.32 m squares for the dancer, 0.30 m cells here); every plant still lands well inside its
tracker cell. The truth is read from the posed skeleton, where the rendered feet really are.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from game.dancer.layout import GROUND, SOLE_FORWARD
from game.dancer.motion import DancerMotion
from game.dancer.planner import STEPPED
from game.dancer.skeleton import ANKLE_HEIGHT, Skeleton, joint_index

if TYPE_CHECKING:
    from game.chart.notes import NoteTrack
    from game.chart.song import Chart

_AXES = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])  # dancer axes -> mat axes (det +1)
MAT_FROM_DANCER = np.block([[_AXES, np.array([[0.0], [0.0], [-GROUND]])], [np.zeros((1, 3)), np.ones((1, 1))]])
_ANKLES = (joint_index("l_ankle"), joint_index("r_ankle"))
# the sole-centre frame in an ankle's frame, with its axes turned to the foot frame's (x right, y toe, z up)
_SOLE_FROM_ANKLE = np.block([[_AXES, np.array([[0.0], [-ANKLE_HEIGHT], [SOLE_FORWARD]])],
                             [np.zeros((1, 3)), np.ones((1, 1))]])


def foot_frames(skeleton: Skeleton) -> np.ndarray:
    """Both feet's frames (2, 4, 4) in the mat frame (``mat`` foot frame: origin at the sole centre, x right,
    y to the toe, z up) from a dancer-frame pose (J, 4, 4)."""
    return MAT_FROM_DANCER @ skeleton.world[_ANKLES, :, :] @ _SOLE_FROM_ANKLE


class DancerFeetPath:
    """The dancer dancing a chart, as the synthetic check's performer: ``pose_at(t)`` (dancer frame) for the
    renderer, ``feet_at(t)`` (sole centres, mat frame) for the truth."""

    def __init__(self, motion: DancerMotion) -> None:
        self.motion = motion

    @classmethod
    def from_chart(cls, chart: Chart) -> DancerFeetPath:
        """The dancer's motion for ``chart``."""
        return cls(DancerMotion.from_chart(chart))

    def pose_at(self, t: float) -> Skeleton:
        """The dancer's skeleton at song time ``t`` (dancer frame, world matrices (J, 4, 4))."""
        return self.motion.pose(t)

    def feet_at(self, t: float) -> np.ndarray:
        """Both soles' centres (2, 3) at song time ``t``, mat frame."""
        return foot_frames(self.pose_at(t))[:, :3, 3]

    def note_times(self, notes: NoteTrack, start: float, end: float) -> list[tuple[float, int]]:
        """(time, panel) of every note of ``notes`` in ``[start, end]`` the dancer steps: the presses a
        perfect tracker reports (a note the planner dropped, unreachable in time, has none)."""
        stepped = notes.mask(*STEPPED) & (self.motion.plan.note_foot >= 0)
        chosen = np.flatnonzero(stepped & (notes.time >= start) & (notes.time <= end))
        return sorted((float(notes.time[i]), int(notes.panel[i])) for i in chosen)
