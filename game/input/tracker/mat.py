"""The dance mat's geometry, defined once: panel layout, marker placement, the foot marker mount.

Mat frame (metres): origin at the centre of the mat, x to the player's right, y forward (towards the
screen and the "up" panel), z up; the mat's top surface is z = 0. The standard DDR 3x3 layout of
``PANEL_SIZE`` cells: left (0) and right (3) in the middle row, down (1) behind and up (2) in front of
the centre cell. The four unused corner cells carry the mat's ArUco markers.
"""

from __future__ import annotations

import numpy as np

PANEL_SIZE = 0.30  # side of one of the 3x3 cells
MAT_SIZE = 3 * PANEL_SIZE
# (column, row) of each panel in the 3x3 grid, column -1..1 along x, row -1..1 along y
PANEL_CELLS = ((-1, 0), (0, -1), (0, 1), (1, 0))  # left, down, up, right
PANEL_CENTERS = np.array(PANEL_CELLS, dtype=np.float64) * PANEL_SIZE  # (4, 2) x, y
CORNER_CELLS = ((-1, -1), (1, -1), (1, 1), (-1, 1))  # back-left, back-right, front-right, front-left
CORNER_CENTERS = np.array(CORNER_CELLS, dtype=np.float64) * PANEL_SIZE
CORNER_MARKER_SIZE = 0.20  # side of the black square of a corner marker

# The foot marker mount: a square plate strapped on the shoe's instep carrying the foot's marker. Foot frame
# (metres): origin at the sole's centre, x to the foot's right, y to the toe, z up (the mat frame for a flat
# foot facing forward). The plate's centre sits FORWARD ahead of and HEIGHT above the sole centre, tilted
# TILT towards the toe (following the shoe's top, and facing the cameras in front of the player).
FOOT_MARKER_SIZE = 0.08  # side of the black square of a foot marker
FOOT_PLATE_SIZE = FOOT_MARKER_SIZE * 8 / 6  # the plate: the marker with a white margin of one cell
FOOT_MARKER_FORWARD = 0.06
FOOT_MARKER_HEIGHT = 0.0865
FOOT_MARKER_TILT = np.radians(11.0)

def panel_at(x: float, y: float) -> int | None:
    """The panel under the mat point (x, y), or None (centre cell, corner cells, off the mat)."""
    col = int(np.floor(x / PANEL_SIZE + 0.5))
    row = int(np.floor(y / PANEL_SIZE + 0.5))
    try:
        return PANEL_CELLS.index((col, row))
    except ValueError:
        return None


def corner_marker_corners(corner: int) -> np.ndarray:
    """The 3D corners (4, 3) of corner marker ``corner`` in ArUco order (top-left, clockwise).

    "Top" is the marker's +y edge: seen from above with y up the page, the marker reads upright.
    """
    cx, cy = CORNER_CENTERS[corner]
    h = CORNER_MARKER_SIZE / 2
    return np.array([[cx - h, cy + h, 0.0], [cx + h, cy + h, 0.0], [cx + h, cy - h, 0.0], [cx - h, cy - h, 0.0]])


def foot_from_marker() -> np.ndarray:
    """The marker's pose (4x4) in the foot frame. Marker frame: x right, y towards the marker's top edge
    (the toe), z out of its face."""
    c, s = np.cos(FOOT_MARKER_TILT), np.sin(FOOT_MARKER_TILT)
    pose = np.eye(4)
    pose[:3, :3] = np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])  # its top edge lower: towards the toe
    pose[:3, 3] = (0.0, FOOT_MARKER_FORWARD, FOOT_MARKER_HEIGHT)
    return pose


def foot_marker_corners() -> np.ndarray:
    """The corners (4, 3) of a foot marker's black square in the marker frame, in ArUco order."""
    h = FOOT_MARKER_SIZE / 2
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])
