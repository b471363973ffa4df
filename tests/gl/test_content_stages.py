"""The generated content stages render to real pictures: varied pixels, sky above and ground below."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from game.render.context import RenderContext
from game.render.stage_renderer import StageRenderer
from game.stages import CameraDesc, find_stage

SIZE = (160, 90)


def render(ctx: RenderContext, name: str, effect: str | None = None, t: float = 5.0,
           camera: CameraDesc | None = None) -> tuple[np.ndarray, list[str]]:
    """One frame of the bundled stage ``name`` (optionally in another effect, from another camera): (RGB image,
    passes run)."""
    color = ctx.texture2d(SIZE, 4, label="test:content:color")
    depth = ctx.renderbuffer(SIZE, "depth24")
    target = ctx.framebuffer([color], depth)
    stage = find_stage(name)
    if camera is not None:
        stage = dataclasses.replace(stage, camera=camera)
    renderer = StageRenderer(ctx, stage, effect_override=effect)
    try:
        target.use()
        passes = renderer.render(t, SIZE)
        return target.read(3), passes
    finally:
        renderer.release()
        for obj in (target, depth, color):
            obj.release()


@pytest.mark.parametrize(("name", "passes"), [("stonehenge", {"shadow_map", "lit"}), ("campus", {"toon", "outline"}),
                                              ("showcase", {"toon", "outline"})])
def test_stage_renders_a_varied_picture(ctx, name, passes):
    image, ran = render(ctx, name)
    assert passes <= set(ran)
    assert image.shape == (SIZE[1], SIZE[0], 3)
    colours = len(np.unique(image.reshape(-1, 3), axis=0))
    assert colours > 200, f"{name}: only {colours} distinct colours"
    assert image.std() > 20.0
    top, bottom = image[: SIZE[1] // 6].mean(axis=(0, 1)), image[-SIZE[1] // 6:].mean(axis=(0, 1))
    assert np.abs(top - bottom).sum() > 30.0, f"{name}: sky and ground look alike"


def test_stonehenge_stones_cast_shadows_on_the_turf(ctx):
    """Against the phong look (no shadows) the shadow effect darkens part of the ground. Seen across the ring
    from the south: the stage's own camera has the sun at its back, the shadows reaching away behind the stones."""
    across = CameraDesc(position=(12.0, 10.0, 36.0), target=(14.0, 0.0, 2.0), fov=55.0, near=0.2, far=900.0)
    lit, _ = render(ctx, "stonehenge", camera=across)
    plain, _ = render(ctx, "stonehenge", effect="phong", camera=across)
    darker = (plain.astype(int).sum(axis=2) - lit.astype(int).sum(axis=2)) > 60
    assert darker.mean() > 0.05, f"only {darker.mean():.1%} of the frame is shadowed"
