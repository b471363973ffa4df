"""Numerical stress tests read back from GL: no NaN or infinite value reaches a pixel, and the picture holds.

Frames go into small float (RGBA32F) targets, so a NaN or inf in a shader would survive to the read-back
instead of being clamped by an 8-bit format. Each test states the behaviour it expects in its docstring.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from game.bench.shadow_truth import render_mask
from game.render import math3d
from game.render.context import RenderContext
from game.render.effects import create_effect
from game.render.effects.base import DrawItem, Material, SceneView, SpotLight
from game.render.stage_renderer import StageRenderer
from game.stages import find_stage

SIZE = (96, 72)
BACKGROUND = (0.25, 0.5, 0.75, 1.0)
EFFECTS = ("phong", "toon", "shadow")


def _mesh(ctx: RenderContext, tm: trimesh.Trimesh, normals: np.ndarray | None = None):
    return ctx.mesh({"in_position": tm.vertices, "in_normal": tm.vertex_normals if normals is None else normals},
                    tm.faces, label="stress")


def _ground(half: float) -> trimesh.Trimesh:
    corners = np.array([[-half, 0, -half], [half, 0, -half], [half, 0, half], [-half, 0, half]], float)
    return trimesh.Trimesh(corners, [[0, 2, 1], [0, 3, 2]], process=False)


def _scene(ctx: RenderContext, s: float = 1.0) -> list[DrawItem]:
    """A ground quad and a box floating above it, scaled by ``s``."""
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    box.unmerge_vertices()
    return [DrawItem(_mesh(ctx, _ground(4.0)), math3d.scale(s), Material(), name="ground"),
            DrawItem(_mesh(ctx, box), math3d.scale(s) @ math3d.translate(0.0, 1.2, 0.0), Material(), name="box")]


def _view(eye, target, light: SpotLight, near: float = 0.1, far: float = 100.0, size=SIZE) -> SceneView:
    eye = np.asarray(eye, float)
    return SceneView(math3d.look_at(eye, np.asarray(target, float)),
                     math3d.perspective(50.0, size[0] / size[1], near, far), eye, size, 0.0, light)


def _frame(ctx: RenderContext, effect_name: str, items: list[DrawItem], view: SceneView,
           params: dict | None = None) -> np.ndarray:
    """RGBA32F frame of ``items`` through ``effect_name``, top row first."""
    color = ctx.texture2d(view.size, 4, "f4", filter="nearest")
    target = ctx.framebuffer([color], ctx.renderbuffer(view.size, "depth24"))
    effect = create_effect(ctx, effect_name, params or {})
    try:
        target.clear(BACKGROUND)
        effect.render(items, view)
        return target.read(4, "f4")
    finally:
        effect.release()
        for obj in (target, target.depth, color):
            obj.release()


def _drawn(frame: np.ndarray) -> np.ndarray:
    return np.abs(frame - BACKGROUND).max(axis=-1) > 1e-4


@pytest.mark.parametrize("height", [9.0, -9.0])
def test_light_straight_above_or_below_renders_finite(ctx: RenderContext, height: float) -> None:
    """Expected: a spotlight exactly above its target casts the box's shadow straight down (the ground under
    the box is darker than beside it); exactly below, the ground's top gets ambient only. No NaN either way."""
    items = _scene(ctx)
    light = SpotLight(position=np.array([0.0, height, 0.0]), target=np.zeros(3), inner_deg=30.0, outer_deg=40.0,
                      near=0.5, far=30.0)
    view = _view([0.0, 6.0, 6.0], [0.0, 0.0, 0.0], light)
    frame = _frame(ctx, "shadow", items, view)
    assert np.isfinite(frame).all() and _drawn(frame).sum() > 0.3 * SIZE[0] * SIZE[1]
    mask = render_mask(ctx, items, view)
    ground = mask.covered & (np.abs(mask.world[..., 1]) < 1e-3)
    under = ground & (np.abs(mask.world[..., 0]) < 0.3) & (np.abs(mask.world[..., 2]) < 0.3)
    beside = ground & (np.abs(mask.world[..., 0]) > 1.5)
    assert under.any() and beside.any()
    if height > 0:
        assert mask.visibility[under].max() < 0.5 and mask.visibility[beside].min() > 0.5
    else:  # the light is below the ground: its top faces away, spot x N.L gives no direct light
        lit = frame[..., :3][ground & beside]
        assert np.allclose(lit, lit[0], atol=1e-5)


@pytest.mark.parametrize("effect_name", EFFECTS)
def test_near_far_ratio_of_a_million_renders_the_scene(ctx: RenderContext, effect_name: str) -> None:
    """Expected: camera and light with near 1e-3 and far 1e3 show what near 0.5 and far 30 show (depth24 is
    enough at these distances): the same covered pixels, and for the shadow effect the same shadow to 1 % of
    the pixels; every pixel is finite."""
    items = _scene(ctx)
    views = []
    for near, far in ((0.5, 30.0), (1e-3, 1e3)):
        light = SpotLight(position=np.array([3.0, 7.0, 2.0]), target=np.zeros(3), near=near, far=far,
                          inner_deg=30.0, outer_deg=40.0)
        views.append(_view([0.0, 4.0, 7.0], [0.0, 0.5, 0.0], light, near=near, far=far))
    frames = [_frame(ctx, effect_name, items, view) for view in views]
    assert all(np.isfinite(frame).all() for frame in frames)
    assert _drawn(frames[1]).mean() > 0.3 and (_drawn(frames[0]) != _drawn(frames[1])).mean() < 0.01
    if effect_name == "shadow":
        shadows = [(m.covered & (m.visibility < 0.5)) for m in (render_mask(ctx, items, v) for v in views)]
        assert shadows[0].sum() > 50 and (shadows[0] != shadows[1]).mean() < 0.01


@pytest.mark.parametrize("s", [1e-3, 1e-1, 1e2, 1e4])
def test_scene_scale_does_not_change_the_shadows(ctx: RenderContext, s: float) -> None:
    """Expected: the scene, light and camera scaled together by 1e-3..1e4 give the same shadow mask as at scale
    1, but for a few pixels along the edges (< 1 % of the covered pixels)."""
    def mask_at(scale: float):
        light = SpotLight(position=np.array([3.0, 7.0, 2.0]) * scale, target=np.zeros(3), near=0.5 * scale,
                          far=30.0 * scale, inner_deg=30.0, outer_deg=40.0)
        view = _view(np.array([0.0, 4.0, 7.0]) * scale, [0.0, 0.5 * scale, 0.0], light, 0.1 * scale, 100.0 * scale)
        mask = render_mask(ctx, _scene(ctx, scale), view, map_size=1024)
        assert np.isfinite(mask.visibility).all()
        return mask.covered, mask.covered & (mask.visibility < 0.5)

    covered, shadowed = mask_at(1.0)
    covered_s, shadowed_s = mask_at(s)
    assert (covered != covered_s).sum() <= 0.01 * covered.sum()
    assert (shadowed != shadowed_s).sum() <= 0.01 * covered.sum()
    assert shadowed.sum() > 100


@pytest.mark.parametrize("effect_name", EFFECTS)
def test_zero_and_negative_scale_in_node_transforms(ctx: RenderContext, effect_name: str) -> None:
    """Expected: items flattened to zero on one axis or on all, and a mirrored (negative scale) item, render
    with no NaN; the mirrored sphere is drawn like the plain one (same pixel count, mirrored image)."""
    sphere = _mesh(ctx, trimesh.creation.icosphere(subdivisions=2, radius=0.8))
    light = SpotLight(position=np.array([0.0, 6.0, 4.0]), target=np.zeros(3), inner_deg=30.0, outer_deg=40.0,
                      near=0.5, far=30.0)
    view = _view([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], light)
    odd = [DrawItem(sphere, math3d.translate(-1.5, 0, 0) @ math3d.scale(0.0, 1.0, 1.0), Material()),
           DrawItem(sphere, math3d.scale(0.0), Material()),
           DrawItem(sphere, math3d.translate(1.5, 0, 0) @ math3d.scale(1.0, 0.0, 0.0), Material())]
    frame = _frame(ctx, effect_name, odd, view, {"edges": True} if effect_name == "toon" else None)
    assert np.isfinite(frame).all()
    plain = _frame(ctx, effect_name, [DrawItem(sphere, np.eye(4), Material())], view)
    mirrored = _frame(ctx, effect_name, [DrawItem(sphere, math3d.scale(-1.0, 1.0, 1.0), Material())], view)
    assert np.isfinite(mirrored).all()
    assert abs(int(_drawn(plain).sum()) - int(_drawn(mirrored).sum())) <= 0.02 * _drawn(plain).sum()
    assert np.abs(mirrored[..., :3] - plain[:, ::-1, :3]).max(axis=-1).mean() < 0.05


@pytest.mark.parametrize("effect_name", EFFECTS)
def test_camera_inside_an_object_sees_its_inside_faces(ctx: RenderContext, effect_name: str) -> None:
    """Expected: from inside a closed box every pixel shows the box (both faces are drawn), finite."""
    box = trimesh.creation.box((4.0, 4.0, 4.0))
    box.unmerge_vertices()
    light = SpotLight(position=np.array([0.5, 1.5, 0.5]), target=np.array([0.0, -2.0, 0.0]), inner_deg=50.0,
                      outer_deg=60.0, near=0.1, far=10.0)
    view = _view([0.0, 0.0, 0.5], [0.0, -0.5, -2.0], light)
    frame = _frame(ctx, effect_name, [DrawItem(_mesh(ctx, box), np.eye(4), Material(), outline=False)], view)
    assert np.isfinite(frame).all()
    assert _drawn(frame).all()


@pytest.mark.parametrize("effect_name", EFFECTS)
def test_degenerate_triangles_and_zero_normals_render_finite(ctx: RenderContext, effect_name: str) -> None:
    """Expected: zero-area triangles draw nothing and zero-length normals shade as unlit, never NaN."""
    tm = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    vertices = tm.vertices.copy()
    vertices[tm.faces[::4]] = vertices[tm.faces[::4, :1]]  # every 4th triangle collapsed to a point
    normals = tm.vertex_normals.copy()
    normals[::3] = 0.0
    mesh = ctx.mesh({"in_position": vertices, "in_normal": normals}, tm.faces, label="stress:degenerate")
    light = SpotLight(position=np.array([2.0, 4.0, 3.0]), target=np.zeros(3), near=0.5, far=20.0)
    frame = _frame(ctx, effect_name, [DrawItem(mesh, np.eye(4), Material())], _view([0, 0.5, 4.0], [0, 0, 0], light))
    assert np.isfinite(frame).all() and _drawn(frame).sum() > 500


@pytest.mark.parametrize("stage", ["simple", "stonehenge", "showcase", "campus"])
def test_bundled_stages_ten_hours_into_a_song_are_finite(ctx: RenderContext, stage: str) -> None:
    """Expected: each bundled stage at song time 10 h (orbiting camera, drifting clouds) renders finite pixels
    that still show the stage (not a blank or a single colour)."""
    renderer = StageRenderer(ctx, find_stage(stage), effect_params_override={"map_size": 512}
                             if find_stage(stage).effect == "shadow" else None)
    color = ctx.texture2d(SIZE, 4, "f4", filter="nearest")
    target = ctx.framebuffer([color], ctx.renderbuffer(SIZE, "depth24"))
    try:
        target.use()
        renderer.render(36_000.0, SIZE)
        frame = target.read(4, "f4")
    finally:
        renderer.release()
        for obj in (target, target.depth, color):
            obj.release()
    assert np.isfinite(frame).all()
    assert frame[..., :3].reshape(-1, 3).std(axis=0).max() > 0.01
