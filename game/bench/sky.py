"""The sky's resolution against its cost and error: each stage's sky shaded at 1, 1/2 and 1/4 of the frame per
axis and scaled up (``SkyDesc.resolution``, game.render.sky), in milliseconds per frame and in 8-bit error
against the full-resolution sky of the same view (max and mean in 1/255 steps, share of pixels within 2/255).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

import numpy as np

from game.bench.frames import START_S
from game.bench.scenes import offscreen_target, release_target
from game.bench.shading import WITHIN
from game.render.sky import Sky

if TYPE_CHECKING:
    from game.bench.timers import FrameTimer
    from game.render.context import RenderContext
    from game.stages.stage import StageDescriptor

RESOLUTIONS = (1.0, 0.5, 0.25)  # full resolution first: the reference of the others


def sky_resolutions(ctx: RenderContext, descriptor: StageDescriptor, size: tuple[int, int], frames: int,
                    timer: FrameTimer) -> list[dict[str, Any]]:
    """One record per resolution of the stage's sky (none for a stage without one)."""
    from game.render.stage_renderer import spot_light, stage_view

    if descriptor.sky.kind == "none":
        return []
    view = stage_view(descriptor, spot_light(descriptor), START_S, size)
    target = offscreen_target(ctx, size, "bench:sky")
    records, reference = [], None
    try:
        for resolution in RESOLUTIONS:
            sky = Sky(ctx, dataclasses.replace(descriptor.sky, resolution=resolution))
            try:
                def draw(_: int, _sky: Sky = sky) -> None:
                    target.use()
                    _sky.render(view)
                record = {"stage": descriptor.name, "resolution": resolution, **timer.measure(draw, frames)}
                image = target.read(3).astype(np.int16)  # the view is fixed: the last timed frame
            finally:
                sky.release()
            reference = image if reference is None else reference
            error = np.abs(image - reference).max(axis=2)
            records.append({**record, "max_error_255": int(error.max()), "mean_error_255": float(error.mean()),
                            "within_2_pct": float(100.0 * (error <= WITHIN).mean())})
    finally:
        release_target(target)
    return records
