"""The dancer's motion and report: touchdowns measured from the pose, smoothness and sanity at the extremes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from game.chart.library import scan_songs
from game.chart.notes import NoteKind
from game.chart.song import Chart
from game.chart.timing import TimingMap
from game.dancer.layout import GROUND
from game.dancer.motion import DancerMotion
from game.dancer.planner import plan_steps
from game.dancer.report import dancer_report, sole_points
from game.dancer.skeleton import JOINTS, forward_kinematics
from tests.unit.test_dancer_planner import D, L, R, U, track

SONGS = Path(__file__).resolve().parents[2] / "assets" / "songs"
PATTERN = [L, D, U, R, U, D, L, R, D, L, U, R]


def chart_of(notes, timing: TimingMap) -> Chart:
    return Chart(difficulty="Edit", meter=1, description="", notes=notes, timing=timing)


def motion_of(rows, timing: TimingMap | None = None) -> tuple[DancerMotion, Chart]:
    timing = timing or TimingMap(0.0, [(0.0, 120.0)])
    chart = chart_of(track(rows, timing), timing)
    return DancerMotion.from_chart(chart), chart


def foot_speed(motion: DancerMotion, start: float, stop: float, step: float = 0.001) -> float:
    """The fastest a sole centre moves (m/s) over [start, stop], from the posed skeleton."""
    times = np.arange(start, stop, step)
    _, xz = sole_points(motion, times)
    height, _ = sole_points(motion, times)
    points = np.concatenate([xz, height[..., None]], axis=-1)
    return float(np.linalg.norm(np.diff(points, axis=0), axis=-1).max() / step)


def test_skeleton_rest_pose_is_human_sized() -> None:
    assert len(JOINTS) >= 15
    rest = forward_kinematics(np.array([0.0, 0.95, 0.0]), np.broadcast_to(np.eye(3), (len(JOINTS), 3, 3)))
    assert 1.5 < rest.position("head")[1] < 1.65  # the head joint; the skull's top is near 1.75 m
    assert abs(rest.position("l_ankle")[1] - 0.08) < 1e-9
    assert rest.position("l_hand")[0] > 0 > rest.position("r_hand")[0]  # the left is +x


def test_feet_touch_down_on_their_panels_at_the_note_times() -> None:
    rows = [(b * 0.5, p) for b, p in enumerate(PATTERN * 3)] + [(20, L), (20, R), (22, U, NoteKind.HOLD, 2.0)]
    motion, chart = motion_of(rows)
    report = dancer_report(chart, motion)
    assert report["contacts"] == report["notes"] == len(rows)
    assert report["contact_error_ms"]["max_abs"] <= 5.0
    assert report["wrong_foot"] == 0 and report["crossovers"] == 0


def test_a_held_foot_stays_flat_on_its_panel() -> None:
    motion, chart = motion_of([(0, L), (1, U, NoteKind.HOLD, 3.0), (2, R), (3, D)])
    hold = chart.notes.kind == int(NoteKind.HOLD)
    start, end = float(chart.notes.time[hold][0]), float(chart.notes.end_time[hold][0])
    foot = plan_steps(chart.notes).note_foot[hold][0]
    height, _ = sole_points(motion, np.linspace(start, end, 200))
    assert np.abs(height[:, foot]).max() < 1e-9


def test_mines_pass_under_no_foot() -> None:
    motion, chart = motion_of([(0, L), (1, R), (3, L, NoteKind.MINE), (3, R, NoteKind.MINE), (5, D)])
    assert dancer_report(chart, motion)["mine_hits"] == 0


def test_pose_is_a_pure_function_of_song_time() -> None:
    motion, _ = motion_of([(b * 0.5, p) for b, p in enumerate(PATTERN)])
    times = np.array([0.3, 1.7, 2.25, 1.7, 0.3])
    batch = motion.pose_batch(times).world
    np.testing.assert_array_equal(batch[0], batch[4])
    np.testing.assert_array_equal(motion.pose(1.7).world, batch[1])
    np.testing.assert_array_equal(DancerMotion(motion.plan, motion.timing).pose(2.25).world, batch[2])


def test_weight_shifts_onto_the_standing_foot_and_arms_swing_in_counter_phase() -> None:
    motion, chart = motion_of([(2, R), (4, D), (6, U)])
    right = motion.plan.feet[1]
    k = int(np.flatnonzero(right.down == chart.notes.time[0])[0])
    t_mid = 0.5 * (right.up[k - 1] + right.down[k])  # the right foot in the air, stepping to the right panel
    feet = motion.feet(t_mid)
    assert not feet.planted[0, 1] and feet.planted[0, 0]
    pelvis_x = motion.pose(t_mid).position("pelvis")[0]
    assert pelvis_x > feet.sole[0, :, 0].mean() + 0.05  # towards the left (+x), the standing foot
    skeleton = motion.pose(float(chart.notes.time[2]))  # one foot on the up panel, the other behind it
    right_forward = skeleton.position("r_ankle")[2] - skeleton.position("l_ankle")[2]
    left_hand_ahead = skeleton.position("l_hand")[2] - skeleton.position("r_hand")[2]
    assert abs(right_forward) > 0.1 and left_hand_ahead * np.sign(right_forward) > 0.05


def test_knees_bend_forward_in_every_frame() -> None:
    motion, chart = motion_of([(b * 0.5, p) for b, p in enumerate(PATTERN * 2)])
    skeleton = motion.pose_batch(np.arange(-1.0, chart.notes.time[-1] + 1.0, 0.01))
    for side in ("l", "r"):
        hip, knee, ankle = (skeleton.position(f"{side}_{j}") for j in ("hip", "knee", "ankle"))
        forward = skeleton.rotation("pelvis")[..., :, 2]
        mid = 0.5 * (hip + ankle)
        assert ((knee - mid) * forward).sum(-1).min() > 0.0


@pytest.mark.parametrize("bpm, beats", [(1000.0, 0.25), (0.5, 1.0), (150.0, 0.25)],
                         ids=["1000 bpm 16ths", "0.5 bpm", "150 bpm 16ths"])
def test_extreme_tempos_stay_finite_and_within_the_speed_limit(bpm: float, beats: float) -> None:
    timing = TimingMap(0.0, [(0.0, bpm)])
    motion, chart = motion_of([(i * beats, PATTERN[i % len(PATTERN)]) for i in range(300)], timing)
    first, last = float(chart.notes.time[0]), float(chart.notes.time[-1])
    span = min(last - first, 4.0)
    times = np.linspace(first - 1.0, first + span + 1.0, 4000)
    assert np.isfinite(motion.pose_batch(times).world).all()
    assert foot_speed(motion, first, first + span, step=min(0.001, span / 4000)) < 10.0
    if bpm > 200:  # too fast for feet: some notes are skipped, the ones taken are still on time
        report = dancer_report(chart, motion)
        assert 0 < report["contacts"] < report["notes"] and report["contact_error_ms"]["max_abs"] <= 5.0


def test_stops_and_warps() -> None:
    timing = TimingMap(0.2, [(0.0, 140.0), (8.0, 70.0)], stops=[(4.0, 1.5), (6.0, 0.25)], warps=[(10.0, 2.0)])
    motion, chart = motion_of([(b * 0.5, PATTERN[b % len(PATTERN)]) for b in range(40)], timing)
    times = np.arange(-0.5, chart.notes.time[-1] + 1.0, 0.002)
    assert np.isfinite(motion.pose_batch(times).world).all()
    assert foot_speed(motion, times[0], times[-1]) < 10.0
    report = dancer_report(chart, motion)
    assert report["contact_error_ms"]["max_abs"] <= 5.0 and report["crossovers"] == 0


def test_ten_hours_in_moves_exactly_as_at_the_start() -> None:
    rows = [(b * 0.5, PATTERN[b % len(PATTERN)]) for b in range(24)]
    early, chart = motion_of(rows)
    late, late_chart = motion_of(rows, TimingMap(-36000.0, [(0.0, 120.0)]))  # the same chart 10 h later
    times = np.arange(0.0, chart.notes.time[-1] + 1.0, 0.001)
    np.testing.assert_allclose(late.pose_batch(times + 36000.0).world, early.pose_batch(times).world, atol=1e-7)
    assert dancer_report(late_chart, late)["contact_error_ms"]["max_abs"] <= 5.0


def test_bundled_easy_charts_meet_the_targets() -> None:
    songs, _ = scan_songs([SONGS])
    charts = [c for s in songs for c in s.charts if c.difficulty in ("Beginner", "Easy", "Medium")]
    assert len(charts) == 9
    for chart in charts:
        report = dancer_report(chart)
        assert report["contacts"] == report["notes"] == chart.notes.judged_count(), chart.difficulty
        assert report["contact_error_ms"]["max_abs"] <= 5.0
        assert report["crossovers"] == 0 and report["wrong_foot"] == 0 and report["mine_hits"] == 0
        assert np.isfinite(DancerMotion.from_chart(chart).pose(float(chart.notes.time[-1]) + 0.1).world).all()
    assert GROUND > 0.0


def test_the_report_measures_the_motion_not_the_plan() -> None:
    class Late(DancerMotion):
        def pose_batch(self, times, feet=None):
            return super().pose_batch(np.asarray(times) - 0.008)  # the animation runs 8 ms behind

    motion, chart = motion_of([(b * 0.5, p) for b, p in enumerate(PATTERN)])
    report = dancer_report(chart, Late(motion.plan, motion.timing))
    assert report["contacts"] == len(PATTERN)
    assert 7.5 < report["contact_error_ms"]["mean"] < 8.5


def test_the_pose_cache_matches_the_exact_pose_and_the_standing_panels_the_feet() -> None:
    """PoseCache blends grid poses: joints within 1.5 mm (the worst is a foot's lift-off, where its speed
    jumps) and rotation entries within 5e-3 of the exact pose, at any time (also far into the song and going
    backwards), and within 1e-4 m at most times; the lean standing-panel lookup agrees with the foot model."""
    from game.dancer.motion import PoseCache

    motion, _ = motion_of([(i * 0.5, PATTERN[i % len(PATTERN)]) for i in range(64)])
    cache = PoseCache(motion)
    rng = np.random.default_rng(5)
    times = np.concatenate([np.arange(0.0, 9.0, 1 / 60), rng.uniform(0.0, 40.0, 200), [36_000.0, 3.0]])
    errors = []
    for t in times:
        exact, blended = motion.pose(t).world, cache.pose(t).world
        errors.append(np.abs(blended[:, :3, 3] - exact[:, :3, 3]).max())
        assert errors[-1] < 1.5e-3, t
        assert np.abs(blended[:, :3, :3] - exact[:, :3, :3]).max() < 5e-3, t
        assert motion.pressed_panels(t) == motion.pressed_panels(t, motion.feet(t)), t
    assert np.median(errors) < 1e-4
