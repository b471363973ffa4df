"""The dance mat's geometry, defined once: panel layout, marker placement, foot size.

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

# The synthetic feet (and the real rig's marker mounts): a box per foot with a marker on its top face.
FOOT_SIZE = (0.12, 0.28, 0.06)  # width (x), length (y), height (z)
FOOT_MARKER_SIZE = 0.09  # side of the black square of a foot marker
FOOT_MARKER_HEIGHT = FOOT_SIZE[2]  # the marker's height above the sole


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
