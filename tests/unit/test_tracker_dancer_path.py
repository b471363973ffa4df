"""The dancer as the synthetic rig's performer: its frame mapped onto the tracker's mat frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from game.chart.loader import load_song
from game.dancer.layout import GROUND, HOME_XZ, sole_target
from game.input.tracker.dancer_path import MAT_FROM_DANCER, DancerFeetPath, foot_frames
from game.input.tracker.mat import panel_at

SONG = Path(__file__).resolve().parents[2] / "assets" / "songs" / "Cam2Dance" / "GearShift"


def to_mat(x: float, z: float) -> np.ndarray:
    """A dancer-frame point on the mat top (x, GROUND, z) in the mat frame."""
    return (MAT_FROM_DANCER @ np.array([x, GROUND, z, 1.0]))[:3]


def test_the_map_is_rigid_and_both_mats_agree_on_the_panels():
    rotation = MAT_FROM_DANCER[:3, :3]
    assert np.allclose(rotation @ rotation.T, np.eye(3)) and np.isclose(np.linalg.det(rotation), 1.0)
    for panel in range(4):
        for foot in range(2):
            point = to_mat(*sole_target(panel, foot))
            assert point[2] == 0.0 and panel_at(point[0], point[1]) == panel
    for foot in range(2):
        assert panel_at(*to_mat(*HOME_XZ[foot])[:2]) is None  # home is the centre cell
    assert to_mat(*HOME_XZ[0])[0] < 0 < to_mat(*HOME_XZ[1])[0]  # the left foot is on the player's left


def test_the_dancer_faces_forward_and_its_soles_are_the_posed_ones():
    chart = load_song(SONG).charts[2]
    dancer = DancerFeetPath.from_chart(chart)
    for t in np.arange(4.0, 7.5, 0.05):
        frames = foot_frames(dancer.pose_at(t))
        assert np.allclose(frames[:, :3, 3], dancer.feet_at(t))
        assert np.allclose(np.linalg.det(frames[:, :3, :3]), 1.0)
        assert (frames[:, 1, 1] > 0.9).all() and (frames[:, 2, 2] > 0.9).all()  # toes forward (+y), tops up
        sole = dancer.motion.feet(t).sole[0]  # the plan's soles, reached by the IK
        assert np.allclose(dancer.feet_at(t), np.c_[-sole[:, 0], sole[:, 2], sole[:, 1] - GROUND], atol=1e-9)


def test_at_each_note_time_a_sole_stands_on_the_notes_panel():
    chart = load_song(SONG).charts[2]
    dancer = DancerFeetPath.from_chart(chart)
    notes = dancer.note_times(chart.notes, 4.0, 7.5)
    assert len(notes) == 9 and notes[0] == (4.3, 0) and notes[1] == (4.3, 3)  # a jump, left + right
    for t, panel in notes:
        feet = dancer.feet_at(t)
        assert any(abs(z) < 1e-6 and panel_at(x, y) == panel for x, y, z in feet)
        before = dancer.feet_at(t - 0.03)
        assert any(z > 0.003 and panel_at(x, y) == panel for x, y, z in before)  # it came down onto it
