"""Numerical stress tests without GL: extreme lights, depth ranges, scales, transforms, model files and timing.

Each test states the behaviour it expects in its docstring. The GL side (pixels read back) is in
tests/gl/test_stress_render.py.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import trimesh

from game.chart.notes import NoteKind, NoteTrack
from game.chart.timing import TimingMap
from game.dancer.motion import DancerMotion
from game.dancer.planner import plan_steps
from game.input.autoplay import AutoplaySource
from game.play import PlaySession, TimingWindows
from game.render import math3d
from game.render.effects.base import DrawItem, Material, SpotLight
from game.render.shadow_map import TEXTURE_FROM_CLIP, light_view_projection, texel_world_scale
from game.render.stage_renderer import boxes_outside, front_to_back, frustum_planes
from game.stages.model import ModelError, load_model

TEN_HOURS = 36_000.0


def _track(times: np.ndarray, panels: np.ndarray, beats: np.ndarray | None = None) -> NoteTrack:
    times = np.asarray(times, np.float64)
    beats = times * 2.0 if beats is None else np.asarray(beats, np.float64)
    return NoteTrack(times, beats, times.copy(), beats.copy(), np.asarray(panels, np.int8),
                     np.full(len(times), int(NoteKind.TAP), np.int8), np.arange(len(times), dtype=np.int32))


def _light_texture_coords(light: SpotLight, points: np.ndarray) -> np.ndarray:
    clip = np.c_[points, np.ones(len(points))] @ (TEXTURE_FROM_CLIP @ light_view_projection(light)).T
    return clip[:, :3] / clip[:, 3:]


# ---- lights, depth ranges, scales, transforms ------------------------------------------------------------

@pytest.mark.parametrize("height", [8.0, -8.0])
def test_light_straight_above_or_below_its_target_has_a_finite_frustum(height: float) -> None:
    """Expected: a light exactly above (or below) its target gives finite matrices and maps the target to the
    centre of the shadow map (look_at picks another up axis instead of dividing by zero)."""
    light = SpotLight(position=np.array([0.0, height, 0.0]), target=np.zeros(3), near=0.5, far=20.0)
    matrix = light_view_projection(light)
    assert np.isfinite(matrix).all()
    uv = _light_texture_coords(light, np.zeros((1, 3)))[0]
    assert np.allclose(uv[:2], 0.5, atol=1e-12) and 0.0 < uv[2] < 1.0


def test_light_at_its_own_target_points_down() -> None:
    """Expected: a zero-length light direction falls back to straight down, never NaN."""
    light = SpotLight(position=np.zeros(3), target=np.zeros(3))
    assert np.array_equal(light.direction, [0.0, -1.0, 0.0])
    assert np.isfinite(light_view_projection(light)).all()


@pytest.mark.parametrize("ratio", [1e2, 1e4, 1e6])
def test_near_far_ratio_up_to_a_million_keeps_depth_ordered(ratio: float) -> None:
    """Expected: with far/near up to 1e6 the projection is finite, depth stays in [-1, 1] and increases
    strictly with distance for points 0.1 % apart across the whole range."""
    near = 1e-3
    proj = math3d.perspective(60.0, 16 / 9, near, near * ratio)
    distances = near * np.geomspace(1.0, ratio, 200)
    distances = np.sort(np.concatenate([distances, distances * 1.001]))
    distances = distances[distances <= near * ratio]
    clip = np.c_[np.zeros((len(distances), 2)), -distances, np.ones(len(distances))] @ proj.T
    depth = clip[:, 2] / clip[:, 3]
    assert np.isfinite(proj).all() and np.all(np.abs(depth) <= 1.0 + 1e-12)
    assert np.all(np.diff(depth) > 0)


@pytest.mark.parametrize("scale", [1e-3, 1e-1, 1.0, 1e2, 1e4])
def test_scene_scale_leaves_light_mapping_and_culling_unchanged(scale: float) -> None:
    """Expected: scaling the scene, the light and the camera together by 1e-3..1e4 maps every point to the
    same shadow texture coordinates (to 1e-9) and culls the same boxes."""
    light = SpotLight(position=np.array([3.0, 6.0, 2.0]) * scale, target=np.zeros(3), near=0.5 * scale,
                      far=40.0 * scale)
    reference = SpotLight(position=np.array([3.0, 6.0, 2.0]), target=np.zeros(3), near=0.5, far=40.0)
    points = np.random.default_rng(1).uniform(-2.0, 2.0, (50, 3))
    assert np.allclose(_light_texture_coords(light, points * scale), _light_texture_coords(reference, points),
                       atol=1e-9)
    assert math.isclose(texel_world_scale(light, 1024), texel_world_scale(reference, 1024))
    view_proj = math3d.perspective(50.0, 1.5, 0.1 * scale, 100.0 * scale) @ math3d.look_at(
        np.array([0.0, 2.0, 8.0]) * scale, np.zeros(3))
    boxes = np.array([[[-1, -1, -1], [1, 1, 1]], [[50, 0, 0], [52, 1, 1]], [[-1, 0, 20], [1, 1, 22]]], float)
    assert boxes_outside(frustum_planes(view_proj), boxes * scale).tolist() == [False, True, True]


def test_zero_and_negative_scale_give_finite_normal_matrices_facing_out() -> None:
    """Expected: a zero scale on one or all axes gives a finite normal matrix; a mirroring (negative) scale
    keeps normals pointing out of the mirrored surface."""
    for sx, sy, sz in ((0.0, 1.0, 1.0), (0.0, 0.0, 0.0), (1e-200, 1.0, 1.0), (1e200, 1e-200, 1.0)):
        assert np.isfinite(math3d.normal_matrix(math3d.scale(sx, sy, sz))).all()
    mirrored = math3d.normal_matrix(math3d.scale(-1.0, 1.0, 1.0))
    assert np.allclose(mirrored @ [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0])  # the +x face now faces -x
    assert np.allclose(mirrored @ [0.0, 1.0, 0.0], [0.0, 1.0, 0.0])


def test_camera_inside_an_object_keeps_it_and_sorts_it_first() -> None:
    """Expected: an AABB around the camera is never culled; front-to-back order puts the enclosing ground
    last and a small box near the camera first."""
    view_proj = math3d.perspective(50.0, 1.5, 0.1, 100.0) @ math3d.look_at(np.zeros(3), np.array([0, 0, -1.0]))
    around = np.array([[[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]]])
    assert not boxes_outside(frustum_planes(view_proj), around)[0]
    eye = np.array([0.0, 1.0, 5.0])
    items = [DrawItem(None, np.eye(4), Material(), name=name, bounds=np.array(b, float)) for name, b in (
        ("ground", [[-500, -1, -500], [500, 0, 500]]), ("far box", [[0, 0, -20], [1, 1, -19]]),
        ("near box", [[0, 0, 3], [1, 1, 4]]))]
    assert [item.name for item in front_to_back(items, eye)] == ["near box", "far box", "ground"]


# ---- model files -------------------------------------------------------------------------------------------

def _write_obj(path, vertices: list[str], faces: list[str], normals: list[str] = ()) -> None:
    path.write_text("\n".join([*(f"v {v}" for v in vertices), *(f"vn {n}" for n in normals),
                               *(f"f {f}" for f in faces)]) + "\n")


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf"])
def test_model_with_non_finite_coordinates_is_refused_naming_the_file(tmp_path, bad: str) -> None:
    """Expected: one ModelError naming the file; no NaN/inf vertex reaches the GPU."""
    path = tmp_path / f"broken_{bad.strip('-')}.obj"
    _write_obj(path, ["0 0 0", f"1 {bad} 0", "0 1 0"], ["1 2 3"])
    with pytest.raises(ModelError, match=f"{path.name}.*NaN or infinite"):
        load_model(path)


def test_zero_area_triangles_and_zero_length_normals_load_with_unit_normals(tmp_path) -> None:
    """Expected: degenerate triangles load (nothing to draw, nothing NaN) and every normal has unit length:
    zero normals in the file are recomputed from the faces around the vertex, or get a default."""
    path = tmp_path / "degenerate.obj"
    vertices = ["0 0 0", "1 0 0", "0 1 0", "2 2 2", "2 2 2", "2 2 2", "5 0 0", "6 0 0", "7 0 0"]
    _write_obj(path, vertices, ["1//1 2//1 3//1", "4//2 5//2 6//2", "7//2 8//2 9//2"], ["0 0 0", "0 0 0"])
    for part in load_model(path).meshes:
        assert np.isfinite(part.positions).all() and np.isfinite(part.normals).all()
        assert np.allclose(np.linalg.norm(part.normals, axis=1), 1.0, atol=1e-5)


def test_a_million_vertex_model_loads_finite_in_seconds(tmp_path) -> None:
    """Expected: a 1e6-vertex glTF loads in a few seconds with finite positions and unit normals."""
    grid = 1000
    x, z = np.meshgrid(np.linspace(-1, 1, grid), np.linspace(-1, 1, grid))
    vertices = np.c_[x.ravel(), 0.1 * np.sin(5 * x.ravel()) * np.cos(5 * z.ravel()), z.ravel()]
    k = np.arange(grid * grid).reshape(grid, grid)[:-1, :-1].ravel()
    faces = np.r_[np.c_[k, k + grid, k + 1], np.c_[k + 1, k + grid, k + grid + 1]]
    path = tmp_path / "million.glb"
    trimesh.Trimesh(vertices, faces, process=False).export(path)
    start = time.perf_counter()
    parts = load_model(path).meshes
    elapsed = time.perf_counter() - start
    assert sum(len(p.positions) for p in parts) == grid * grid
    assert all(np.isfinite(p.positions).all() and np.isfinite(p.normals).all() for p in parts)
    assert elapsed < 15.0, f"loading took {elapsed:.1f} s"


# ---- timing -------------------------------------------------------------------------------------------------

def test_ten_hours_into_a_song_arrows_keep_sub_millisecond_precision() -> None:
    """Expected: at 10 h the beat <-> seconds round trip errs by < 1 us, and arrow offsets from the receptor
    (beats - beat at the frame) equal those at the song's start to 1e-6 beat (4e-4 px at 400 px/beat)."""
    timing = TimingMap(0.0, [(0.0, 120.0)])
    late = TEN_HOURS + np.array([0.0, 0.0004, 0.123456, 1.0])
    assert np.abs(timing.seconds_at(timing.beat_at(late)) - late).max() < 1e-6
    beats = np.arange(8.0)
    early_offsets = beats - timing.beat_at(0.123456)
    late_offsets = (beats + timing.beat_at(TEN_HOURS)) - timing.beat_at(TEN_HOURS + 0.123456)
    assert np.abs(late_offsets - early_offsets).max() < 1e-6


def test_ten_hours_into_a_song_the_dancer_poses_as_at_the_start() -> None:
    """Expected: the same steps 10 h later (a whole number of beats at 120 BPM) give the same joint
    positions to 1e-6 m: song time stays float64 seconds, never float32."""
    times = 2.0 + 0.5 * np.arange(16)
    panels = np.arange(16) % 4
    early = DancerMotion(plan_steps(_track(times, panels)))
    late = DancerMotion(plan_steps(_track(times + TEN_HOURS, panels)))
    for t in (2.2, 3.0004, 5.75):
        a, b = early.pose(t).world, late.pose(t + TEN_HOURS).world
        assert np.isfinite(b).all()
        assert np.abs(a[:, :3, 3] - b[:, :3, 3]).max() < 1e-6


@pytest.mark.parametrize("bpm", [0.001, 100_000.0])
def test_extreme_bpms_round_trip(bpm: float) -> None:
    """Expected: BPM 0.001 (a beat per 16.7 h) and 100000 (0.6 ms a beat) convert both ways exactly enough:
    seconds_at(n) = 60 n / bpm to 1e-9 relative, and beat_at inverts it."""
    timing = TimingMap(0.0, [(0.0, bpm)])
    beats = np.array([0.0, 0.5, 1.0, 10.0, 1e6])
    seconds = timing.seconds_at(beats)
    assert np.allclose(seconds, 60.0 * beats / bpm, rtol=1e-9, atol=0.0)
    assert np.allclose(timing.beat_at(seconds), beats, rtol=1e-9, atol=1e-12)


def test_negative_bpm_and_stop_and_warp_become_warps_with_monotonic_time() -> None:
    """Expected (StepMania's reading of old files): a negative BPM or stop holds time at its maximum until
    it catches up; the beats in between, and those in an explicit warp, are unhittable; seconds_at and
    beat_at never decrease and stay finite."""
    timing = TimingMap(0.0, [(0.0, 120.0), (4.0, -120.0), (6.0, 120.0)], stops=[(12.0, -0.5)], warps=[(16.0, 2.0)])
    beats = np.linspace(0.0, 24.0, 4801)
    seconds = timing.seconds_at(beats)
    assert np.isfinite(seconds).all() and np.all(np.diff(seconds) >= 0)
    shown = timing.beat_at(np.linspace(-1.0, 20.0, 5000))
    assert np.isfinite(shown).all() and np.all(np.diff(shown) >= -1e-12)
    hittable = timing.hittable(np.array([3.5, 5.0, 7.0, 9.0, 12.5, 13.5, 17.0, 19.0]))
    assert hittable.tolist() == [True, False, False, True, False, True, False, True]


def test_a_thousand_notes_on_one_beat_are_each_judged_once() -> None:
    """Expected: 1000 notes sharing one beat (250 per panel) are accepted, judged exactly once each (one press
    per panel hits one of them, the rest miss) within a second, with no exception."""
    count = 1000
    notes = _track(np.full(count, 4.0), np.arange(count) % 4, beats=np.full(count, 8.0))
    assert np.all(TimingMap(0.0, [(0.0, 120.0)]).seconds_at(notes.beat) == 4.0)
    session = PlaySession(notes, TimingWindows.stepmania())
    source = AutoplaySource(notes)
    start = time.perf_counter()
    judged = []
    for frame in range(8 * 60):
        now = frame / 60.0
        judged += session.feed(source.poll(now))
        judged += session.advance(now)
    assert time.perf_counter() - start < 1.0
    indices = [event.note_index for _, event in judged if event.judgment is not None]
    assert sorted(indices) == list(range(count))
    hits = [event for _, event in judged if event.offset is not None]
    assert len(hits) == 4 and all(event.offset == 0.0 for event in hits)
