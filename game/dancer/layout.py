"""GL-free layout of the dance mat and the dancer's frame.

Dancer frame: metres, y up, the dancer faces +z, so its left is +x and its right is -x. The mat is a 3x3
grid of squares centred at the origin; the four arrow panels are the edge squares: left (+x), down (-z,
behind), up (+z, in front), right (-x). Its top is at ``GROUND`` (the dancer's soles rest there).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from game.chart.pads import DANCE_SINGLE

if TYPE_CHECKING:
    from game.stages.stage import DancerDesc

PITCH = 0.32  # centre-to-centre distance of the mat's squares
PANEL_SIZE = 0.29  # side of one panel square
MAT_HEIGHT = 0.025  # the mat's thickness: the soles stand on its top
GROUND = MAT_HEIGHT
MAT_SIZE = 3 * PITCH + 0.06
LEFT, DOWN, UP, RIGHT = (DANCE_SINGLE.index(n) for n in ("left", "down", "up", "right"))
FEET = ("left", "right")
# panel centres (x, z) in the dancer frame, indexed by panel (left, down, up, right)
PANEL_XZ = DANCE_SINGLE.mat_xz * PITCH
# where each foot (0 left, 1 right) stands between steps: on the centre square, hip width apart
HOME_XZ = np.array([[0.11, 0.0], [-0.11, 0.0]])
SOLE_FORWARD = 0.045  # the sole's centre lies this far in front of the ankle
FOOT_INSET = 0.04  # on the up/down panels a foot stands this far towards its own side of the centre
# By default the dancer faces +z, the stage camera (as the stages' lights assume), so the mat is seen from the
# front: its left panel is on the screen's right. 180 turns its back to the camera ("follow me": the panels
# then sit where the track's arrows are).
DEFAULT_FACING_DEG = 0.0


def lateral(xz: np.ndarray) -> np.ndarray:
    """How far to the dancer's right a point (…, 2) lies (the right is -x)."""
    return -np.asarray(xz, np.float64)[..., 0]


def sole_target(panel: int, foot: int) -> np.ndarray:
    """Where ``foot``'s sole centre goes on ``panel`` (x, z): the centre, nudged to its side on up/down."""
    xz = PANEL_XZ[panel].copy()
    if panel in (DOWN, UP):
        xz[0] += FOOT_INSET if foot == 0 else -FOOT_INSET
    return xz


def panel_under(xz: np.ndarray) -> np.ndarray:
    """The panel (0..3) whose square contains each sole centre (…, 2), or -1 (centre square, off the mat)."""
    xz = np.asarray(xz, np.float64)
    d = np.abs(xz[..., None, :] - PANEL_XZ)  # (…, 4, 2)
    inside = (d <= PANEL_SIZE / 2).all(axis=-1)
    return np.where(inside.any(axis=-1), inside.argmax(axis=-1), -1)


def placement_matrix(position: Sequence[float] = (0.0, 0.0, 0.0), scale: float = 1.0,
                     facing_deg: float = DEFAULT_FACING_DEG) -> np.ndarray:
    """Stage from dancer frame: turn ``facing_deg`` about y (0 faces +z), scale, then move to ``position``."""
    a = math.radians(facing_deg)
    m = np.eye(4)
    m[:3, :3] = scale * np.array([[math.cos(a), 0.0, math.sin(a)], [0.0, 1.0, 0.0],
                                  [-math.sin(a), 0.0, math.cos(a)]])
    m[:3, 3] = position
    return m


def placement_of(desc: DancerDesc) -> np.ndarray:
    """The placement a stage's ``[dancer]`` table (parsed by the stage loader) asks for."""
    return placement_matrix(desc.position, desc.scale, desc.facing_deg)
