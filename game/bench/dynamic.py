"""How moving casters are best added to a cached static shadow map: blit, copy or redraw (the bench's "dynamic").

A synthetic stage of about ``static_vertices`` static vertices (icospheres on a ground plane) and one
moving caster (a 5k-triangle sphere standing in for the dancer, moved every frame) is rendered from a
spotlight; each strategy's per-frame shadow-map update is timed with ``glFinish`` around it, so the
figure is the GPU's work as well as the CPU's. The mover carries its world bounds, as the dancer does, so
blit and copy restore only the rectangle it covered and covers (``shadow_map.caster_rect``).
``python run_game.py bench`` runs it (``"dynamic_update"``).
A third way, a separate dynamic map sampled beside the static one, is not built: it saves the copy but
doubles the filter's taps in every lit fragment: on llvmpipe, this stage's 1280x720 lit pass took 341 ms with
4 Poisson taps and 500 ms with 8, against at most ~9 ms for the copy.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from game.render import math3d
from game.render.effects.base import DrawItem, Material, SpotLight
from game.render.shadow_map import (
    DYNAMIC_UPDATES,
    ShadowMapPass,
    copy_image_available,
    light_key,
    light_view_projection,
)

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.resources import Mesh

MOVER_RADIUS = 0.5
LIGHT = SpotLight(position=np.array([-4.0, 9.0, 5.0]), target=np.zeros(3), inner_deg=35.0, outer_deg=45.0,
                  near=1.0, far=40.0)


def bench_scene(ctx: RenderContext, static_vertices: int = 60_000) -> tuple[list[DrawItem], DrawItem, list[Mesh]]:
    """Static casters with about ``static_vertices`` vertices, one moving caster, and the meshes made."""
    import trimesh

    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.3)
    dancer = trimesh.creation.icosphere(subdivisions=4, radius=MOVER_RADIUS)
    ground = trimesh.creation.box((12.0, 0.1, 12.0))
    meshes = [ctx.mesh({"in_position": m.vertices, "in_normal": m.vertex_normals}, m.faces, label=f"bench:{name}")
              for name, m in (("ball", ball), ("dancer", dancer), ("ground", ground))]
    count = max(1, (static_vertices - len(ground.vertices)) // len(ball.vertices))
    side = int(np.ceil(np.sqrt(count)))
    static = [DrawItem(meshes[2], math3d.translate(0.0, -0.05, 0.0), Material(), name="ground")]
    for k in range(count):
        x, z = (k % side - (side - 1) / 2) * 0.9, (k // side - (side - 1) / 2) * 0.9
        static.append(DrawItem(meshes[0], math3d.translate(x, 0.3, z), Material(), name=f"ball{k}"))
    moving = DrawItem(meshes[1], math3d.translate(0.0, 1.5, 0.0), Material(), static=False, name="dancer")
    return static, moving, meshes


def time_updates(shadow: ShadowMapPass, static: Sequence[DrawItem], moving: DrawItem, frames: int) -> list[float]:
    """Milliseconds of each frame's map update (after a warm-up frame), the moving caster shifted per frame."""
    light_vp, key = light_view_projection(LIGHT), light_key(LIGHT)
    times = []
    for frame in range(frames + 1):
        centre = np.array([np.sin(frame * 0.3), 1.5, np.cos(frame * 0.3)])
        moving.model = math3d.translate(*centre)
        moving.bounds = np.stack([centre - MOVER_RADIUS, centre + MOVER_RADIUS])  # as the dancer's, per frame
        shadow.ctx.gl.glFinish()
        start = time.perf_counter()
        shadow.update(static, [moving], light_vp, key)
        shadow.ctx.gl.glFinish()
        if frame:
            times.append((time.perf_counter() - start) * 1000.0)
    return times


def measure(ctx: RenderContext, sizes: Sequence[int] = (1024, 2048), frames: int = 15,
            static_vertices: int = 60_000) -> dict[tuple[str, int], float]:
    """Median update time (ms) per (strategy, map size); strategies the driver lacks are left out."""
    static, moving, meshes = bench_scene(ctx, static_vertices)
    results = {}
    try:
        for size in sizes:
            for update in DYNAMIC_UPDATES:
                if update == "copy" and not copy_image_available(ctx):
                    continue
                shadow = ShadowMapPass(ctx, size, 1.0, 2.0, update)
                try:
                    results[(update, size)] = statistics.median(time_updates(shadow, static, moving, frames))
                finally:
                    shadow.release()
    finally:
        for mesh in meshes:
            mesh.release()
    return results
