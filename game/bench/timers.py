"""Frame and pass timers for the benchmark: CPU time, wall time with glFinish, GPU time from timer queries.

``cpu_ms`` is the time the draw call takes to return (Python, PyOpenGL and the driver's submission);
``frame_ms`` adds the wait for the GPU (``glFinish``); ``gpu_ms`` comes from a ``GL_TIME_ELAPSED`` query
around the draw (``--gpu-timers``; the context's Query reads the 64-bit result through the raw entry
point, since PyOpenGL's wrapped ``glGetQueryObjectui64v`` crashes). Per-pass figures wrap the methods that
run each pass on the instance (bench only): between glFinish barriers, or one timer query per pass.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.stage_renderer import StageRenderer

# (attribute path on the StageRenderer, method, pass name, only for this effect) of the methods running each pass
PASS_METHODS = (
    (("sky",), "render", "sky", None),
    (("effect", "shadow_map"), "update", "shadow", "shadow"),
    (("effect",), "_lit", "lit", "shadow"),
    (("effect",), "render", "lit", "phong"),  # phong's one pass is its render
    (("effect",), "_toon_pass", "toon", "toon"),
    (("effect",), "_outline_pass", "outline", "toon"),
    (("effect", "edge_pass"), "render", "edges", "toon"),
)


def median_ms(values: list[float]) -> float | None:
    """The median in milliseconds of values in seconds (None for none)."""
    return 1e3 * statistics.median(values) if values else None


class FrameTimer:
    """Times whole frames; ``gpu`` adds a timer query around each."""

    def __init__(self, ctx: RenderContext, gpu: bool = False) -> None:
        self.ctx = ctx
        self.query = ctx.query("time_elapsed", label="bench:frame") if gpu else None

    def measure(self, draw: Callable[[int], Any], frames: int, warmup: int = 1) -> dict[str, Any]:
        """Medians over ``frames`` calls of ``draw(frame_index)`` after ``warmup`` untimed ones, and GL calls."""
        ctx, gl = self.ctx, self.ctx.gl
        cpu, wall, gpu, calls = [], [], [], {}
        for k in range(warmup + frames):
            gl.glFinish()
            ctx.begin_frame()
            start = time.perf_counter()
            if self.query is not None:
                with self.query:
                    draw(k)
            else:
                draw(k)
            issued = time.perf_counter()
            gl.glFinish()
            done = time.perf_counter()
            stats = ctx.frame_stats()
            if k < warmup:
                continue
            cpu.append(issued - start)
            wall.append(done - start)
            calls = stats
            if self.query is not None:
                gpu.append(self.query.result * 1e-9)
        return {"cpu_ms": median_ms(cpu), "frame_ms": median_ms(wall), "gpu_ms": median_ms(gpu),
                "gl_calls": calls.get("gl_calls"), "draw_calls": calls.get("draw_calls"),
                "uniform_calls": calls.get("uniform_calls")}

    def release(self) -> None:
        """Release the query."""
        if self.query is not None:
            self.query.release()


@contextmanager
def pass_timing(renderer: StageRenderer, gpu: bool) -> Iterator[dict[str, list[float]]]:
    """Seconds spent in each pass of ``renderer`` while the block runs: pass name -> one value per call.

    The pass methods are wrapped on their instances and restored afterwards. Without ``gpu`` each pass runs
    between glFinish barriers (its CPU and GPU time together); with it, a timer query per pass.
    """
    ctx = renderer.ctx
    spent: dict[str, list[float]] = {}
    wrapped = []
    query = ctx.query("time_elapsed", label="bench:pass") if gpu else None
    for path, method, name, effect in PASS_METHODS:
        if effect is not None and effect != renderer.effect_name:
            continue
        owner: Any = renderer
        for attribute in path:
            owner = getattr(owner, attribute, None)
        if owner is None or not hasattr(owner, method):
            continue
        original = getattr(owner, method)

        def timed(*args: Any, _original=original, _name=name, **kwargs: Any) -> Any:
            if query is not None:
                with query:
                    result = _original(*args, **kwargs)
                spent.setdefault(_name, []).append(query.result * 1e-9)
                return result
            ctx.gl.glFinish()
            start = time.perf_counter()
            result = _original(*args, **kwargs)
            ctx.gl.glFinish()
            spent.setdefault(_name, []).append(time.perf_counter() - start)
            return result

        setattr(owner, method, timed)
        wrapped.append((owner, method))
    try:
        yield spent
    finally:
        for owner, method in wrapped:
            delattr(owner, method)  # the class's method shows through again
        if query is not None:
            query.release()
