"""Shadow sweep: every map size x filter of a scene, timed and scored against shadow rays; the bias sweep.

For each scene the rays are cast once: from a mask at ``mask_size`` (the pixel centres) and from one
``supersample`` times larger (the coverage truth). Each setting then costs one mask (its errors) and a few
timed frames of the shadow effect at ``frame_size`` (see ``time_setting``). The Pareto front is over (time,
coverage error: mean |visibility - 4x4 lit fraction|), the time being that of a game-like frame (a moving
caster blitted into the cached map); the recommended setting is the front's knee (least normalised sum).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import trimesh

from game.bench.scenes import ShadowScene, offscreen_target, release_target
from game.bench.shadow_truth import coverage_truth, render_mask, shadow_errors, shadow_truth
from game.bench.timers import FrameTimer
from game.render import math3d
from game.render.effects.base import DrawItem, Material
from game.render.effects.shadow import FILTERS, ShadowEffect, ShadowParams

if TYPE_CHECKING:
    from game.render.context import RenderContext

DEFAULT_SETTING = (ShadowParams.filter, ShadowParams.map_size)  # the shadow effect's own defaults


def default_setting(scene: str) -> tuple[str, int]:
    """(filter, map size) a scene is drawn with by default: a bundled stage's own parameters where it names
    them (Stonehenge), else the shadow effect's defaults (the synthetic scene, any stage without them)."""
    from game.stages import BUNDLED_STAGES, find_stage

    if not (BUNDLED_STAGES / f"{scene}.toml").exists():
        return DEFAULT_SETTING
    stage = find_stage(scene)
    params = ShadowParams.parse(stage.effect_params) if stage.effect == "shadow" else ShadowParams()
    return params.filter, params.map_size


BIAS_SCALES = (0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0)


@dataclass(frozen=True)
class SweepConfig:
    """What the shadow sweep covers."""

    sizes: tuple[int, ...] = (256, 512, 1024, 2048, 4096)
    filters: tuple[str, ...] = FILTERS
    mask_size: tuple[int, int] = (160, 120)
    frame_size: tuple[int, int] = (1280, 720)
    frames: int = 5
    supersample: int = 4
    bias_sizes: tuple[int, ...] = (512, 2048)


class ScoredScene:
    """A scene with its ray truths cast once, ready to score masks."""

    def __init__(self, ctx: RenderContext, scene: ShadowScene, config: SweepConfig) -> None:
        self.ctx, self.scene, self.config = ctx, scene, config
        self.view = scene.at_size(config.mask_size)
        reference = render_mask(ctx, scene.items, self.view, filter="none", map_size=1024)
        self.truth = shadow_truth(reference, scene.rays, scene.view.light, scene.ray_eps)
        self.coverage = coverage_truth(ctx, scene.items, self.view, scene.rays, config.supersample, scene.ray_eps)

    def errors(self, **params: Any) -> dict[str, float]:
        """The error figures of the mask rendered with ``params``."""
        mask = render_mask(self.ctx, self.scene.items, self.view, **params)
        return shadow_errors(mask, self.truth, self.coverage)


def time_setting(ctx: RenderContext, scene: ShadowScene, params: dict, size: tuple[int, int], frames: int,
                 timer: FrameTimer) -> dict[str, Any]:
    """Frame figures of the shadow effect with ``params``, as the game draws it: static map cached, one moving
    caster (the dancer's stand-in, ``scene.mover``) added to it every frame. Also ``static_frame_ms`` (no
    moving caster) and ``map_frame_ms`` (the static map re-rendered every frame)."""
    center, radius = scene.mover
    ball = trimesh.creation.icosphere(subdivisions=3, radius=radius)
    mesh = ctx.mesh({"in_position": ball.vertices, "in_normal": ball.vertex_normals}, ball.faces,
                    label="bench:mover")
    mover = DrawItem(mesh, np.eye(4), Material(), static=False, name="mover")
    effect = ShadowEffect(ctx, params)
    target = offscreen_target(ctx, size, "bench:shadow")
    view = scene.at_size(size)
    try:
        def draw(items: list[DrawItem]) -> None:
            target.use()
            target.clear((0.0, 0.0, 0.0, 1.0))
            effect.render(items, view)

        def moving(k: int) -> None:
            mover.model = math3d.translate(center[0] + 0.2 * radius * np.sin(k), center[1], center[2])
            draw([*scene.items, mover])

        def fresh(_: int) -> None:
            effect.invalidate_static()
            draw(scene.items)

        figures = timer.measure(moving, frames)
        figures["static_frame_ms"] = timer.measure(lambda _: draw(scene.items), frames)["frame_ms"]
        figures["map_frame_ms"] = timer.measure(fresh, max(1, frames // 2))["frame_ms"]
        return figures
    finally:
        effect.release()
        release_target(target)
        mesh.release()


def sweep(ctx: RenderContext, scene: ShadowScene, config: SweepConfig, timer: FrameTimer) -> list[dict[str, Any]]:
    """One record per (size, filter), and one for the scene's default setting where the grid misses it (a
    --quick grid): the timing and error figures."""
    scored = ScoredScene(ctx, scene, config)
    settings = [(name, size) for size in config.sizes for name in config.filters]
    default = default_setting(scene.name)
    if default not in settings:
        settings.append(default)  # the Pareto report marks it: it must be measured
    records = []
    for name, size in settings:
        params = {"map_size": size, "filter": name}
        record = {"scene": scene.name, "size": size, "filter": name}
        record.update(time_setting(ctx, scene, params, config.frame_size, config.frames, timer))
        record.update(scored.errors(**params))
        records.append(record)
    return records


def bias_sweep(ctx: RenderContext, scene: ShadowScene, config: SweepConfig) -> list[dict[str, Any]]:
    """Acne and peter-panning (light leaking into contact shadows) against each bias, scaled around its default.

    ``polygon_offset`` scales bias_slope and bias_constant together; ``normal_offset`` scales normal_offset.
    """
    scored = ScoredScene(ctx, scene, config)
    defaults = ShadowParams()
    records = []
    for knob, size, scale in ((k, n, s) for k in ("polygon_offset", "normal_offset") for n in config.bias_sizes
                              for s in BIAS_SCALES):
        params = {"map_size": size, "filter": DEFAULT_SETTING[0]}
        if knob == "polygon_offset":
            params.update(bias_slope=defaults.bias_slope * scale, bias_constant=defaults.bias_constant * scale)
        else:
            params["normal_offset"] = defaults.normal_offset * scale
        records.append({"scene": scene.name, "knob": knob, "scale": scale, **params, **scored.errors(**params)})
    return records


def time_key(record: dict[str, Any]) -> float:
    """The time a record is ranked by: GPU time where measured, else the frame's wall time."""
    return record["gpu_ms"] if record.get("gpu_ms") is not None else record["frame_ms"]


def pareto_front(records: Sequence[dict[str, Any]], error: str = "coverage_error_pct") -> list[dict[str, Any]]:
    """The records no other beats in both time and ``error`` (sorted by time)."""
    ordered = sorted(records, key=lambda r: (time_key(r), r[error]))
    front, best = [], float("inf")
    for record in ordered:
        if record[error] < best:
            front.append(record)
            best = record[error]
    return front


def recommend(front: Sequence[dict[str, Any]], error: str = "coverage_error_pct") -> dict[str, Any]:
    """The front's knee: least time + error, each normalised to its range over the front."""
    times = [time_key(r) for r in front]
    errors = [r[error] for r in front]

    def norm(value: float, values: list[float]) -> float:
        span = max(values) - min(values)
        return (value - min(values)) / span if span > 0 else 0.0

    return min(front, key=lambda r: norm(time_key(r), times) + norm(r[error], errors))
