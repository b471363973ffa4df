"""The dancer drawn through the stage renderer with each effect: visible, lit panels, shadows, no leaks."""

from __future__ import annotations

import numpy as np
import pytest

from game.dancer.motion import DancerMotion
from game.render.context import RenderContext
from game.render.dancer_view import DancerFigure, DancerView
from game.render.stage_renderer import StageRenderer
from game.stages import find_stage
from tests.unit.test_dancer_planner import D, L, R, U, track

SIZE = (256, 192)


def frame(ctx: RenderContext, renderer: StageRenderer, t: float, extra=()) -> np.ndarray:
    color = ctx.texture2d(SIZE, 4, label="test:dancer:color")
    depth = ctx.renderbuffer(SIZE, "depth24")
    target = ctx.framebuffer([color], depth)
    try:
        target.use()
        renderer.render(t, SIZE, extra)
        return target.read(3).astype(np.int32)
    finally:
        for obj in (target, depth, color):
            obj.release()


def live(ctx: RenderContext) -> dict[str, int]:
    """GL objects alive per kind (created minus released), kinds with none left out."""
    alive = {kind: c["created"] - c["released"] for kind, c in ctx.stats().items()}
    return {kind: n for kind, n in alive.items() if n}


@pytest.fixture(scope="module")
def motion() -> DancerMotion:
    from game.dancer.planner import plan_steps
    return DancerMotion(plan_steps(track([(b, p) for b, p in enumerate([L, D, U, R] * 4)])))


@pytest.mark.parametrize("effect", ["phong", "toon", "shadow"])
def test_dancer_is_drawn_with_each_effect_and_released(ctx: RenderContext, motion: DancerMotion,
                                                       effect: str) -> None:
    before = live(ctx)
    renderer = StageRenderer(ctx, find_stage("simple"), effect)
    view = DancerView(ctx, motion)
    try:
        bare = frame(ctx, renderer, 0.6)
        items = view.items(0.6)
        assert all(not i.static and i.casts_shadow and i.outline for i in items if i.name.startswith("dancer/"))
        drawn = frame(ctx, renderer, 0.6, items)
        changed = np.abs(drawn - bare).sum(axis=2) > 30
        assert changed.mean() > 0.01  # the figure and its mat cover a visible part of the frame
        ys, xs = np.nonzero(changed)
        assert abs(xs.mean() - SIZE[0] / 2) < SIZE[0] / 4  # near the middle: the dancer stands at the origin
        if effect == "shadow":
            assert "shadow_dynamic" in renderer.last_passes or "shadow_map" in renderer.last_passes
        if effect == "toon":
            assert "outline" in renderer.last_passes
    finally:
        view.release()
        renderer.release()
    assert live(ctx) == before


def test_lit_panels_and_moving_feet_change_the_picture(ctx: RenderContext, motion: DancerMotion) -> None:
    renderer = StageRenderer(ctx, find_stage("simple"), "phong")
    figure = DancerFigure(ctx)
    try:
        pose = motion.pose(0.0)
        dark = frame(ctx, renderer, 0.0, figure.items(pose, (False,) * 4))
        lit = frame(ctx, renderer, 0.0, figure.items(pose, (True,) * 4))
        assert (lit.sum(axis=2) - dark.sum(axis=2)).max() > 60  # brighter where the panels are
        stepped = frame(ctx, renderer, 0.0, figure.items(motion.pose(1.25), (False,) * 4))
        assert (np.abs(stepped - dark).sum(axis=2) > 30).sum() > 20  # the pose moved
    finally:
        figure.release()
        renderer.release()
    assert not figure.meshes
    with pytest.raises(RuntimeError):
        figure.items(motion.pose(0.0))


def test_the_body_is_one_skinned_mesh_inside_its_bounds(ctx: RenderContext, motion: DancerMotion) -> None:
    """One draw for the whole body: vertices rewritten per pose, all inside the item's bounds, every joint's
    part where the skeleton puts it, the colours looked up in the palette."""
    from game.dancer.geometry import body_parts
    from game.dancer.skeleton import joint_index
    from game.render.dancer_view import PALETTE, TEXELS, panel_rgba

    figure = DancerFigure(ctx)
    try:
        for t in (0.0, 1.25):
            pose = motion.pose(t)
            items = figure.items(pose, (True, False, False, True))
            assert [i.name for i in items] == ["dancer/body", "mat/boxes", "mat/arrows"]
            body = items[0]
            assert body.mesh.dynamic and not body.static and body.casts_shadow and body.cull_back
            rows = np.frombuffer(body.mesh.vertices.read(), np.float32).reshape(body.mesh.vertex_count, -1)
            lo, hi = body.bounds
            assert (rows[:, :3] >= lo - 1e-4).all() and (rows[:, :3] <= hi + 1e-4).all()
            assert np.allclose(np.linalg.norm(rows[:, 3:6], axis=1), 1.0, atol=1e-4)
            head = next(part for joint, _, part in body_parts() if joint == "head")
            expected = (np.c_[head[0], np.ones(len(head[0]))] @ pose.world[joint_index("head")].T)[:, :3]
            found = np.linalg.norm(rows[:, None, :3] - expected[None, :8], axis=2).min(axis=0)
            assert found.max() < 1e-5  # the head's vertices moved with the head joint
        mat = items[1]
        assert mat.material.texture is figure.palettes[0b1001] and body.material.texture is figure.palettes[0]
        texels = mat.material.texture.read()[0]
        assert np.allclose(texels[TEXELS.index("shirt")], PALETTE["shirt"], atol=1e-6)
        assert np.allclose(texels[TEXELS.index("panel0"):], panel_rgba((True, False, False, True)), atol=1e-6)
    finally:
        figure.release()
    assert not figure.palettes
