"""The synthetic stereo rig (rendered by our renderer) against OpenCV: projection, calibration, tracking."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from PIL import Image

from game.chart.loader import load_song
from game.input.tracker.calibrate import StereoCalibration, calibrate_stereo, load_image_pairs
from game.input.tracker.check import run_check
from game.input.tracker.markers import MarkerDetector, corner_id, foot_id
from game.input.tracker.mat import corner_marker_corners
from game.input.tracker.synthetic import SyntheticRig, true_calibration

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


def test_rendered_markers_sit_where_opencv_projects_them(rig):
    left, right = rig.render_feet(np.array([[-0.08, 0.0, 0.0], [0.08, 0.0, 0.04]]))  # feet on the centre
    for camera, image in zip(rig.cameras, (left, right), strict=True):
        seen = MarkerDetector().detect(image)
        assert {corner_id(0, c) for c in range(4)} | {foot_id(0, 0), foot_id(0, 1)} <= set(seen)
        rvec, _ = cv2.Rodrigues(camera.r)
        for corner in range(4):
            expected = cv2.projectPoints(corner_marker_corners(corner), rvec, camera.t, camera.k, None)[0]
            assert np.abs(seen[corner_id(0, corner)] - expected.reshape(4, 2)).max() < 0.35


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


def test_tracker_recovers_feet_and_steps_of_a_chart(gl_window, calibration, tmp_path):
    notes = load_song(SONG).charts[2].notes  # Medium: a jump, quarters and eighths on all panels
    report = run_check(gl_window.ctx, notes, 4.0, 7.5, FPS, calibration=calibration, frames_dir=tmp_path)
    assert report["frames"] == 211 and report["lost_foot_frames"] == 0
    assert report["mean_error_cm"] < 1.0 and report["max_error_cm"] < 2.0
    assert report["notes"] >= 8 and report["missed"] == 0 and report["extra"] == 0
    assert report["event_error_ms"]["max_abs"] < 1000.0 / FPS
    frame = np.asarray(Image.open(tmp_path / "stereo_0060.png"))
    assert frame.shape == (480, 1280, 3) and frame.std() > 20  # the pair was rendered and saved
