"""The sky at reduced resolution (game.render.sky): close to the full-resolution sky, drawn into the bound target
and viewport, its own target following the viewport's size, every object released."""

from __future__ import annotations

import dataclasses

import numpy as np

from game.render.context import RenderContext
from game.render.effects.base import SceneView
from game.render.math3d import look_at, perspective
from game.render.sky import Sky
from game.stages.stage import CloudsDesc, SkyDesc

CLOUDY = SkyDesc(top=(0.16, 0.22, 0.46), horizon=(0.98, 0.62, 0.36), bottom=(0.30, 0.24, 0.20),
                 clouds=CloudsDesc(coverage=0.45, color=(1.0, 0.72, 0.55), scale=70.0, height=120.0))


def view_of(size: tuple[int, int], t: float = 3.0) -> SceneView:
    eye = np.array([0.0, 1.6, 8.0])
    return SceneView(look_at(eye, (0.0, 4.0, 0.0)), perspective(60.0, size[0] / size[1], 0.1, 100.0), eye, size, t,
                     None)


def sky_image(ctx: RenderContext, desc: SkyDesc, size: tuple[int, int]) -> np.ndarray:
    color = ctx.texture2d(size, 4, label="test:sky")
    target = ctx.framebuffer([color])
    sky = Sky(ctx, desc)
    try:
        target.use()
        sky.render(view_of(size))
        return target.read(3).astype(np.int16)
    finally:
        for obj in (sky, target, color):
            obj.release()


def test_half_resolution_is_close_to_full(ctx: RenderContext) -> None:
    size = (640, 360)  # looking up into the clouds: more edges than a stage's view (1280x720 there: mean 0.75)
    full = sky_image(ctx, dataclasses.replace(CLOUDY, resolution=1.0), size)
    half = sky_image(ctx, CLOUDY, size)
    error = np.abs(full - half).max(axis=2)
    assert full.std() > 10  # a gradient with clouds, not a flat fill
    # cloud edges lose their sharpest texels; the rest is the same picture
    assert error.mean() < 2.0 and (error <= 2).mean() > 0.8 and error.max() < 64


def test_the_sky_fills_the_bound_viewport_and_restores_it(ctx: RenderContext) -> None:
    size = (160, 96)
    color = ctx.texture2d(size, 4, label="test:sky:viewport")
    target = ctx.framebuffer([color])
    sky = Sky(ctx, CLOUDY)
    try:
        target.clear((0.0, 0.0, 0.0, 1.0))
        ctx.set_viewport((40, 0, 80, 96))  # the middle half of the target's width
        sky.render(view_of((80, 96)))
        assert ctx.draw_framebuffer == target.glo and ctx.viewport == (40, 0, 80, 96)
        assert sky.low is not None and sky.low.size == (40, 48)
        image = target.read(3).astype(np.int16)
        assert image[:, :40].max() == 0 and image[:, 120:].max() == 0  # outside the viewport: untouched
        # inside: the same sky as an 80x96 frame of its own (a shifted or flipped upscale would differ a lot)
        alone = sky_image(ctx, CLOUDY, (80, 96))
        assert np.abs(image[:, 40:120] - alone).max() <= 1
        target.use()
        sky.render(view_of(size))
        assert sky.low.size == (80, 48)  # remade for the new viewport
    finally:
        for obj in (sky, target, color):
            obj.release()


def test_release_frees_every_object(ctx: RenderContext) -> None:
    before = set(ctx.live_objects())
    sky = Sky(ctx, CLOUDY)
    color = ctx.texture2d((64, 64), 4)
    target = ctx.framebuffer([color])
    target.use()
    sky.render(view_of((64, 64)))
    sky.release()
    sky.release()  # idempotent
    assert set(ctx.live_objects()) - before == {target, color}
    target.release()
    color.release()
