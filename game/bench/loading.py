"""Loading: seconds from the stage file on disk to its first finished frame, and the stage's asset sizes."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

from game.bench.scenes import offscreen_target, release_target
from game.stages import load_stage, stage_counts

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.stages.stage import StageDescriptor


def stage_loading(ctx: RenderContext, descriptor: StageDescriptor, size: tuple[int, int]) -> dict[str, Any]:
    """Parse the TOML, load and upload the models, build the effect and draw one frame (glFinish'd)."""
    from game.render.stage_renderer import StageRenderer

    target = offscreen_target(ctx, size, "bench:loading")
    try:
        ctx.gl.glFinish()
        start = time.perf_counter()
        stage = load_stage(descriptor.path, descriptor.root)
        parsed = time.perf_counter()
        renderer = StageRenderer(ctx, stage)
        built = time.perf_counter()
        try:
            target.use()
            renderer.render(0.0, size)
            ctx.gl.glFinish()
            done = time.perf_counter()
        finally:
            renderer.release()
    finally:
        release_target(target)
    files = {str(ref.path.name): ref.path.stat().st_size for ref in stage.models}
    vertices, triangles = stage_counts(stage)
    return {"stage": stage.name, "seconds_to_first_frame": done - start, "parse_s": parsed - start,
            "build_s": built - parsed, "first_frame_s": done - built, "model_bytes": files,
            "stage_file_bytes": stage.path.stat().st_size, "vertices": vertices, "triangles": triangles}
