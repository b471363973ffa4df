"""ArUco markers: which id marks what, marker images, and detection in camera images (OpenCV).

Ids come from the 4x4 dictionary: corner ``c`` (0..3, see ``mat.CORNER_CELLS``) of player ``p``'s
mat is ``4 p + c``; player ``p``'s foot ``f`` (0 left, 1 right) is ``8 + 2 p + f``.
"""

from __future__ import annotations

import cv2
import numpy as np

MAX_PLAYERS = 2
CORNERS = 4


def corner_id(player: int, corner: int) -> int:
    """The marker id of one corner of a player's mat."""
    return CORNERS * player + corner


def foot_id(player: int, foot: int) -> int:
    """The marker id worn on one foot of a player."""
    return CORNERS * MAX_PLAYERS + 2 * player + foot


def dictionary() -> cv2.aruco.Dictionary:
    """The marker dictionary every marker comes from."""
    return cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)


def marker_image(marker: int, cell_px: int = 16, quiet_cells: float = 1.0) -> np.ndarray:
    """The marker as a uint8 grey image: 6x6 cells (border included) and a white quiet zone around."""
    inner = cv2.aruco.generateImageMarker(dictionary(), marker, 6 * cell_px)
    pad = int(round(quiet_cells * cell_px))
    return cv2.copyMakeBorder(inner, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=255)


class MarkerDetector:
    """Finds markers in an image: ``detect(image) -> {id: (4, 2) float64 pixel corners}``.

    Corners come in ArUco order (the marker's top-left first, clockwise), refined to sub-pixel.
    """

    def __init__(self) -> None:
        params = cv2.aruco.DetectorParameters()
        params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        params.cornerRefinementWinSize = 3
        # at most 0.6 of a marker cell: small foot markers (cells of ~4 px) get a 2 px window, which halves
        # their corner error against OpenCV's default 0.3 (a 1 px window)
        params.relativeCornerRefinmentWinSize = 0.6
        params.cornerRefinementMinAccuracy = 0.01
        params.cornerRefinementMaxIterations = 50
        self._detector = cv2.aruco.ArucoDetector(dictionary(), params)

    def detect(self, image: np.ndarray) -> dict[int, np.ndarray]:
        """Markers seen in an RGB or grey uint8 image."""
        grey = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY) if image.ndim == 3 else image
        corners, ids, _rejected = self._detector.detectMarkers(grey)
        if ids is None:
            return {}
        return {int(i): c.reshape(4, 2).astype(np.float64) for i, c in zip(ids.ravel(), corners, strict=True)}
