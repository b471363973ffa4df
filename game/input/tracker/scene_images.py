"""Images for the synthetic rig's textures (GL-free): the mat with its corner markers, the foot marker
plates, and a chessboard. Each is drawn as a map view (row 0 at +y)."""

from __future__ import annotations

import cv2
import numpy as np

from game.input.tracker.markers import corner_id, foot_id, marker_image
from game.input.tracker.mat import (
    CORNER_CENTERS,
    CORNER_MARKER_SIZE,
    MAT_SIZE,
    PANEL_CENTERS,
    PANEL_SIZE,
)
from game.input.tracker.rig_calibration import ChessboardSpec

MAT_MARGIN = 0.05  # mat border beyond the 3x3 cells (m)
MAT_EXTENT = MAT_SIZE + 2 * MAT_MARGIN
PANEL_COLORS = ((230, 80, 160), (60, 170, 240), (60, 200, 120), (245, 200, 60))  # left, down, up, right


def _paste_marker(image: np.ndarray, marker: int, center_px: tuple[float, float], side_px: int) -> None:
    """Draw a marker's black square (``side_px`` wide) centred at (column, row) of an RGB map image."""
    square = cv2.resize(marker_image(marker, cell_px=32, quiet_cells=0), (side_px, side_px),
                        interpolation=cv2.INTER_NEAREST)
    c0, r0 = int(round(center_px[0] - side_px / 2)), int(round(center_px[1] - side_px / 2))
    image[r0:r0 + side_px, c0:c0 + side_px] = square[..., None]


def mat_image(player: int = 0, px_per_m: int = 1000) -> np.ndarray:
    """The mat seen from above, ``MAT_EXTENT`` square: coloured panels, grey centre, white corner cells
    with the player's corner markers."""
    n = int(round(MAT_EXTENT * px_per_m))
    image = np.full((n, n, 3), 45, np.uint8)

    def to_px(x: float, y: float) -> tuple[float, float]:
        return (x + MAT_EXTENT / 2) * px_per_m, (MAT_EXTENT / 2 - y) * px_per_m

    def cell(center: np.ndarray, color: tuple[int, ...], inset: float) -> None:
        c, r = to_px(*center)
        h = (PANEL_SIZE / 2 - inset) * px_per_m
        image[int(r - h):int(r + h), int(c - h):int(c + h)] = color

    cell(np.zeros(2), (110, 110, 120), 0.01)
    for panel, center in enumerate(PANEL_CENTERS):
        cell(center, PANEL_COLORS[panel], 0.01)
        c, r = to_px(*center)
        cv2.circle(image, (int(c), int(r)), int(0.07 * px_per_m), (255, 255, 255), -1)
    for corner, center in enumerate(CORNER_CENTERS):
        cell(center, (250, 250, 250), 0.01)
        _paste_marker(image, corner_id(player, corner), to_px(*center), int(round(CORNER_MARKER_SIZE * px_per_m)))
    return image


def foot_plate_image(player: int, foot: int, cell_px: int = 32) -> np.ndarray:
    """A foot's marker plate (``mat.FOOT_PLATE_SIZE`` square): the marker with a white margin of half a
    cell, its top edge (the toe's side) at row 0."""
    return np.repeat(marker_image(foot_id(player, foot), cell_px, quiet_cells=1.0)[..., None], 3, axis=2)


def chessboard_image(spec: ChessboardSpec, square_px: int = 32) -> tuple[np.ndarray, tuple[float, float]]:
    """The board with a one-square white border, and its (x, y) extent in metres from the first inner
    corner: the image covers x in [-2 s, (cols + 1) s], y in [-2 s, (rows + 1) s] (s = square), row 0 at
    the largest y."""
    cols, rows = spec.cols + 3, spec.rows + 3
    a, b = np.meshgrid(np.arange(cols), np.arange(rows)[::-1])
    black = ((a + b) % 2 == 0) & (a > 0) & (a < cols - 1) & (b > 0) & (b < rows - 1)
    cells = np.where(black, 20, 235).astype(np.uint8)
    image = np.repeat(np.repeat(cells, square_px, axis=0), square_px, axis=1)
    return np.repeat(image[..., None], 3, axis=2), (cols * spec.square, rows * spec.square)
