"""The stereo foot tracker: ArUco markers seen by two calibrated cameras, triangulated onto the mat.

Each player's mat is located once from its corner markers (their known places, ``mat.corner_marker_corners``,
against their pixels in the left image). A foot's marker is posed by a rigid fit of its four triangulated
corners to the marker's square, and the sole centre follows from the mount
(``mat.foot_from_marker``), so a tilted or turned foot is placed right. A foot whose marker is not seen
in both images (hidden by a leg, say) is NaN in that frame. :func:`probe_cameras` tells whether two cameras
exist; :class:`CameraFootTracker` reads them as a :class:`FootTracker`.
"""

from __future__ import annotations

import glob
import sys
import time
from collections.abc import Callable

import cv2
import numpy as np

from game.input.tracker.interface import FEET, FeetFrame
from game.input.tracker.markers import CORNERS, MarkerDetector, corner_id, foot_id
from game.input.tracker.mat import corner_marker_corners, foot_from_marker, foot_marker_corners
from game.input.tracker.rig_calibration import StereoCalibration

DOWN_HEIGHT = 0.02  # a sole below this height counts as down (the tracker's own flag)
MIN_CORNER_MARKERS = 2  # corner markers (4 points each) needed to place a mat
_SOLE_IN_MARKER = np.linalg.inv(foot_from_marker())[:, 3]  # the sole centre in the marker frame (homogeneous)


def triangulate(calibration: StereoCalibration, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """3D points (N, 3) in the left camera's frame from matching pixel points (N, 2) of both images."""
    undistorted = [cv2.undistortPoints(p.reshape(-1, 1, 2), k, d, P=k).reshape(-1, 2).T
                   for p, k, d in ((left, calibration.k1, calibration.d1), (right, calibration.k2, calibration.d2))]
    p1, p2 = calibration.projections()
    homogeneous = cv2.triangulatePoints(p1, p2, undistorted[0], undistorted[1])
    return (homogeneous[:3] / homogeneous[3]).T


def fit_rigid(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The 4x4 rotation + translation that best maps ``source`` points onto ``target`` (Kabsch)."""
    cs, ct = source.mean(axis=0), target.mean(axis=0)
    u, _, vt = np.linalg.svd((source - cs).T @ (target - ct))
    flip = np.diag([1.0, 1.0, np.sign(np.linalg.det(vt.T @ u.T))])
    rotation = vt.T @ flip @ u.T
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rotation, ct - rotation @ cs
    return pose


class StereoTracker:
    """Feet from one stereo image pair at a time: ``track(left, right, t) -> FeetFrame``."""

    def __init__(self, calibration: StereoCalibration, players: int = 1) -> None:
        self.calibration = calibration
        self.players = players
        self.detector = MarkerDetector()
        self.mat_from_camera: list[np.ndarray | None] = [None] * players
        self._marker_square = foot_marker_corners()

    def track(self, left: np.ndarray, right: np.ndarray, t: float) -> FeetFrame:
        """Detect, triangulate and place every foot; a foot seen in one image only is NaN."""
        seen_l, seen_r = self.detector.detect(left), self.detector.detect(right)
        position = np.full((self.players, FEET, 3), np.nan)
        for player in range(self.players):
            if self.mat_from_camera[player] is None:
                self.mat_from_camera[player] = self._locate_mat(player, seen_l, seen_r)
            pose = self.mat_from_camera[player]
            if pose is None:
                continue
            for foot in range(FEET):
                marker = foot_id(player, foot)
                if marker in seen_l and marker in seen_r:
                    corners = triangulate(self.calibration, seen_l[marker], seen_r[marker]) @ pose[:3, :3].T
                    marker_pose = fit_rigid(self._marker_square, corners + pose[:3, 3])
                    position[player, foot] = (marker_pose @ _SOLE_IN_MARKER)[:3]
        return FeetFrame(t, position, position[..., 2] < DOWN_HEIGHT)

    def _locate_mat(self, player: int, seen_l: dict, seen_r: dict) -> np.ndarray | None:
        """The camera-to-mat transform from the corner markers seen in both images, or None.

        The pose comes from the left image alone (PnP of every seen corner): across the mat's 60 cm its
        rotation is ~0.06 deg off, where a rigid fit of the triangulated corners, bound by the stereo
        depth error, is ~0.7 deg off (3 mm in height at a foot).
        """
        markers = [corner for corner in range(CORNERS)
                   if corner_id(player, corner) in seen_l and corner_id(player, corner) in seen_r]
        if len(markers) < MIN_CORNER_MARKERS:
            return None
        mat = np.vstack([corner_marker_corners(corner) for corner in markers])
        pixels = np.vstack([seen_l[corner_id(player, corner)] for corner in markers])
        _, rvec, tvec = cv2.solvePnP(mat, pixels, self.calibration.k1, self.calibration.d1,
                                     flags=cv2.SOLVEPNP_ITERATIVE)
        rotation = cv2.Rodrigues(rvec)[0].T  # mat from camera
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = rotation, -rotation @ tvec.ravel()
        return pose


def probe_cameras(indices: tuple[int, int] = (0, 1)) -> bool:
    """Whether two cameras open and deliver a frame; fast and silent when there are none."""
    if sys.platform.startswith("linux") and len(glob.glob("/dev/video*")) < 2:
        return False
    logging = cv2.utils.logging
    previous = logging.getLogLevel()
    logging.setLogLevel(logging.LOG_LEVEL_SILENT)  # OpenCV warns on stderr for every missing device
    captures = [cv2.VideoCapture(i) for i in indices]
    try:
        return all(c.isOpened() and c.read()[0] for c in captures)
    finally:
        for capture in captures:
            capture.release()
        logging.setLogLevel(previous)


class CameraFootTracker:
    """A FootTracker over two live cameras: each ``frames(now)`` reads one image pair, stamped with the
    song time the ``clock`` gives at the grab (frames that fail to arrive are skipped)."""

    def __init__(self, tracker: StereoTracker, clock: Callable[[], float], indices: tuple[int, int] = (0, 1)):
        self.tracker = tracker
        self.players = tracker.players
        self.clock = clock
        self.captures = [cv2.VideoCapture(i) for i in indices]
        self.seconds_per_pair = 0.0  # the latest detection + triangulation time

    def frames(self, now: float) -> list[FeetFrame]:
        """The feet in the newest image pair (grabbed together, then decoded)."""
        if not all(c.grab() for c in self.captures):
            return []
        t = min(self.clock(), now)
        images = [c.retrieve()[1] for c in self.captures]
        if any(i is None for i in images):
            return []
        start = time.perf_counter()
        frame = self.tracker.track(*(cv2.cvtColor(i, cv2.COLOR_BGR2RGB) for i in images), t)
        self.seconds_per_pair = time.perf_counter() - start
        return [frame]

    def close(self) -> None:
        """Release both cameras."""
        for capture in self.captures:
            capture.release()
