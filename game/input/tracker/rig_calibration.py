"""Stereo calibration from chessboard image pairs (OpenCV), and the calibration file.

A calibration holds both cameras' intrinsics (K, distortion) and the right camera's pose in the left
camera's frame (R, T: x_right = R x_left + T), in metres; it is saved as JSON, written atomically.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from game.atomic import write_text_atomic
from game.userfile import read_user_text

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp")


class CalibrationError(ValueError):
    """Calibration input or file that cannot be used; the message names the file or the problem."""


@dataclass(frozen=True)
class ChessboardSpec:
    """A chessboard of ``cols`` x ``rows`` inner corners, ``square`` metres apart."""

    cols: int = 9
    rows: int = 6
    square: float = 0.04

    def object_points(self) -> np.ndarray:
        """The inner corners in the board's own frame (z = 0), in OpenCV's detection order."""
        grid = np.mgrid[0 : self.cols, 0 : self.rows].T.reshape(-1, 2)
        return np.hstack([grid * self.square, np.zeros((grid.shape[0], 1))]).astype(np.float32)


@dataclass(frozen=True)
class StereoCalibration:
    """Both cameras' intrinsics and their relative pose; ``rms`` is the stereo reprojection error (px)."""

    size: tuple[int, int]  # image width, height
    k1: np.ndarray
    d1: np.ndarray
    k2: np.ndarray
    d2: np.ndarray
    r: np.ndarray
    t: np.ndarray
    rms: float = 0.0

    def projections(self) -> tuple[np.ndarray, np.ndarray]:
        """The 3x4 projection matrices of undistorted pixels, left camera frame = world."""
        return self.k1 @ np.hstack([np.eye(3), np.zeros((3, 1))]), self.k2 @ np.hstack([self.r, self.t.reshape(3, 1)])

    def to_dict(self) -> dict[str, object]:
        return {"size": list(self.size), "rms_px": self.rms,
                **{name: getattr(self, name).tolist() for name in ("k1", "d1", "k2", "d2", "r", "t")}}

    def save(self, path: Path) -> None:
        """Write the calibration as JSON (atomically)."""
        write_text_atomic(path, json.dumps(self.to_dict(), indent=1) + "\n")

    @staticmethod
    def load(path: Path) -> StereoCalibration:
        """Read a calibration file; CalibrationError names the file and the problem."""
        try:
            data = json.loads(read_user_text(path, 1 << 20))
            arrays = {name: np.asarray(data[name], dtype=np.float64) for name in ("k1", "d1", "k2", "d2", "r", "t")}
            size = (int(data["size"][0]), int(data["size"][1]))
        except KeyError as exc:
            raise CalibrationError(f"{path}: not a stereo calibration file (no {exc} entry)") from None
        except (OSError, ValueError, TypeError, IndexError, OverflowError, RecursionError) as exc:
            raise CalibrationError(f"{path}: not a stereo calibration file ({str(exc)[:200]})") from None
        shapes = {"k1": (3, 3), "k2": (3, 3), "r": (3, 3)}
        for name, shape in shapes.items():
            if arrays[name].shape != shape:
                raise CalibrationError(f"{path}: {name} must be a 3x3 matrix")
        if arrays["t"].size != 3:
            raise CalibrationError(f"{path}: t must have 3 values")
        return StereoCalibration(size, **arrays, rms=float(data.get("rms_px", 0.0)))


def find_chessboard(image: np.ndarray, spec: ChessboardSpec) -> np.ndarray | None:
    """The board's inner corners (N, 1, 2) float32 refined to sub-pixel, or None if it is not seen whole."""
    grey = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY) if image.ndim == 3 else image
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    found, corners = cv2.findChessboardCorners(grey, (spec.cols, spec.rows), flags=flags)
    if not found:
        return None
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
    return cv2.cornerSubPix(grey, corners, (5, 5), (-1, -1), criteria)


def calibrate_stereo(pairs: list[tuple[np.ndarray, np.ndarray]], spec: ChessboardSpec | None = None,
                     min_views: int = 5) -> StereoCalibration:
    """Calibrate two cameras from image pairs of one chessboard (pairs where either view misses it are
    skipped). Pixels are square; lens distortion is modelled by k1, k2 (no tangential term, no k3)."""
    spec = spec or ChessboardSpec()
    if not pairs:
        raise CalibrationError("calibration: no image pairs")
    height, width = pairs[0][0].shape[:2]
    objects, left, right = [], [], []
    for image_l, image_r in pairs:
        corners_l, corners_r = find_chessboard(image_l, spec), find_chessboard(image_r, spec)
        if corners_l is not None and corners_r is not None:
            objects.append(spec.object_points())
            left.append(corners_l)
            right.append(corners_r)
    if len(objects) < min_views:
        raise CalibrationError(f"calibration: the {spec.cols}x{spec.rows} chessboard was found in both images "
                               f"of {len(objects)} pairs out of {len(pairs)}; at least {min_views} are needed")
    flags = cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3 | cv2.CALIB_FIX_ASPECT_RATIO  # square pixels
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 100, 1e-9)
    size = (width, height)
    _, k1, d1, _, _ = cv2.calibrateCamera(objects, left, size, np.eye(3), None, flags=flags, criteria=criteria)
    _, k2, d2, _, _ = cv2.calibrateCamera(objects, right, size, np.eye(3), None, flags=flags, criteria=criteria)
    rms, k1, d1, k2, d2, r, t, _, _ = cv2.stereoCalibrate(
        objects, left, right, k1, d1, k2, d2, size, flags=cv2.CALIB_FIX_INTRINSIC, criteria=criteria)
    return StereoCalibration(size, k1, d1.ravel(), k2, d2.ravel(), r, t.ravel(), float(rms))


def load_image_pairs(folder: Path) -> list[tuple[np.ndarray, np.ndarray]]:
    """Image pairs ``left_<name>`` / ``right_<name>`` from a folder, as RGB arrays, in name order."""
    folder = Path(folder)
    if not folder.is_dir():
        raise CalibrationError(f"{folder}: calibration image folder not found")
    pairs = []
    for left in sorted(p for p in folder.glob("left_*") if p.suffix.lower() in IMAGE_SUFFIXES):
        right = left.with_name("right_" + left.name[len("left_"):])
        if not right.exists():
            raise CalibrationError(f"{left}: no matching {right.name}")
        images = [cv2.imread(str(p), cv2.IMREAD_COLOR) for p in (left, right)]
        for path, image in zip((left, right), images, strict=True):
            if image is None:
                raise CalibrationError(f"{path}: cannot be read as an image")
        pairs.append(tuple(cv2.cvtColor(i, cv2.COLOR_BGR2RGB) for i in images))
    if not pairs:
        raise CalibrationError(f"{folder}: no left_*.png / right_*.png image pairs")
    return pairs
