"""The synthetic stereo rig (our renderer drawing the virtual dancer with foot markers) against OpenCV:
projection, calibration, tracking a chart excerpt."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from PIL import Image

from game.chart.loader import load_song
from game.input.tracker.dancer_path import DancerFeetPath, foot_frames
from game.input.tracker.markers import MarkerDetector, corner_id, foot_id
from game.input.tracker.mat import corner_marker_corners, foot_from_marker, foot_marker_corners
from game.input.tracker.rig_calibration import StereoCalibration, calibrate_stereo, load_image_pairs
from game.input.tracker.stereo import StereoTracker
from game.tracker_check.check import run_check
from game.tracker_check.rig import SyntheticRig, true_calibration

SONG = Path(__file__).resolve().parents[2] / "assets" / "songs" / "Cam2Dance" / "GearShift"
FPS = 60.0


@pytest.fixture(scope="module")
def rig(gl_window):
    rig = SyntheticRig(gl_window.ctx)  # 640x480 cameras
    yield rig
    rig.release()


@pytest.fixture(scope="module")
def board_pairs(rig):
    return [rig.render_board(pose) for pose in rig.board_poses(12)]


@pytest.fixture(scope="module")
def calibration(board_pairs, rig):
    return calibrate_stereo(board_pairs, rig.chessboard)


@pytest.fixture(scope="module")
def chart():
    return load_song(SONG).charts[2]  # Medium: a jump, quarters and eighths on all panels, a quick retap


def project(camera, points: np.ndarray) -> np.ndarray:
    rvec, _ = cv2.Rodrigues(camera.r)
    return cv2.projectPoints(points, rvec, camera.t, camera.k, None)[0].reshape(-1, 2)


def test_rendered_markers_sit_where_opencv_projects_them(rig, chart):
    skeleton = DancerFeetPath.from_chart(chart).pose_at(5.0)  # right foot on its panel, left one swinging
    square = np.c_[foot_marker_corners(), np.ones(4)]
    for camera, image in zip(rig.cameras, rig.render_dancer(skeleton), strict=True):
        seen = MarkerDetector().detect(image)
        corners = [c for c in range(4) if corner_id(0, c) in seen]  # the dancer may hide a far one
        assert len(corners) >= 3 and {foot_id(0, 0), foot_id(0, 1)} <= set(seen)
        for corner in corners:
            expected = project(camera, corner_marker_corners(corner))
            assert np.abs(seen[corner_id(0, corner)] - expected).max() < 0.35
        for foot, frame in enumerate(foot_frames(skeleton)):  # the plates ride on the posed feet
            expected = project(camera, (frame @ foot_from_marker() @ square.T).T[:, :3])
            assert np.abs(seen[foot_id(0, foot)] - expected).max() < 0.8


def test_a_marker_hidden_in_one_image_leaves_its_foot_unseen(rig, chart):
    skeleton = DancerFeetPath.from_chart(chart).pose_at(6.0)
    left, right = rig.render_dancer(skeleton)
    corners = project(rig.cameras[0], (foot_frames(skeleton)[0] @ foot_from_marker() @
                                       np.c_[foot_marker_corners(), np.ones(4)].T).T[:, :3])
    (c0, r0), (c1, r1) = corners.min(axis=0).astype(int) - 2, corners.max(axis=0).astype(int) + 3
    left = left.copy()
    left[r0:r1, c0:c1] = (40, 50, 90)  # a trouser leg in front of the left shoe's marker
    frame = StereoTracker(true_calibration(rig.cameras)).track(left, right, 6.0)
    assert np.isnan(frame.position[0, 0]).all()
    assert np.linalg.norm(frame.position[0, 1] - DancerFeetPath.from_chart(chart).feet_at(6.0)[1]) < 0.01


def test_calibration_recovers_the_rig(calibration, rig):
    truth = true_calibration(rig.cameras)
    assert calibration.rms < 0.5
    for k, k_true in ((calibration.k1, truth.k1), (calibration.k2, truth.k2)):
        assert k[0, 0] == pytest.approx(k_true[0, 0], rel=0.01)
        assert k[:2, 2] == pytest.approx(k_true[:2, 2], abs=3.0)
    assert calibration.t == pytest.approx(truth.t, abs=0.005)
    angle = np.degrees(np.arccos(np.clip((np.trace(calibration.r @ truth.r.T) - 1) / 2, -1, 1)))
    assert angle < 0.2


def test_calibration_from_image_files_and_its_saved_file(board_pairs, rig, tmp_path):
    for i, (left, right) in enumerate(board_pairs[:8]):
        Image.fromarray(left).save(tmp_path / f"left_{i:02d}.png")
        Image.fromarray(right).save(tmp_path / f"right_{i:02d}.png")
    calibration = calibrate_stereo(load_image_pairs(tmp_path), rig.chessboard)
    assert calibration.rms < 0.5
    calibration.save(tmp_path / "calibration.json")
    loaded = StereoCalibration.load(tmp_path / "calibration.json")
    assert loaded.size == (640, 480) and loaded.rms == calibration.rms
    assert np.array_equal(loaded.k1, calibration.k1) and np.array_equal(loaded.t, calibration.t)


def test_tracker_recovers_the_dancers_feet_and_steps(gl_window, chart, calibration, tmp_path):
    report = run_check(gl_window.ctx, chart, 4.0, 7.5, FPS, calibration=calibration, frames_dir=tmp_path)
    assert report["frames"] == 211 and report["lost_foot_frames"] < 0.1 * 2 * report["frames"]
    assert report["mean_error_cm"] < 1.0 and report["max_error_cm"] < 2.5
    assert report["notes"] == 9 and report["missed"] == 0 and report["extra"] == 0
    assert report["event_error_ms"]["max_abs"] < 1000.0 / FPS
    frame = np.asarray(Image.open(tmp_path / "stereo_0060.png"))
    assert frame.shape == (480, 1280, 3) and frame.std() > 20  # the pair was rendered and saved
