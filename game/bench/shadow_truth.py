"""Shadow masks from the renderer against shadow rays cast by trimesh from the same surface points.

The shadow effect's mask variant (``output="mask"``) gives per pixel the visibility, the world position and
the world normal. From each point trimesh casts a ray toward the light (embree when installed, else its own
engine); a hit means "in shadow". Shared by tests/gl/test_shadow_truth.py and the benchmark, which adds a
coverage truth: the same rays from a mask rendered ``factor`` times larger, averaged per pixel, give the lit
fraction of each pixel (4x4 samples by default), against which filtered (soft) visibility is scored.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from scipy import ndimage

from game.render.effects.base import DrawItem, SceneView, SpotLight
from game.render.effects.shadow import ShadowEffect

if TYPE_CHECKING:
    import trimesh

    from game.render.context import RenderContext

RAY_EPS = 1e-3  # ray origins leave the surface along its normal by this much (world units)
RAY_CHUNK = 200_000  # rays per call: bounds the memory of trimesh's own (non-embree) engine


class Mask(NamedTuple):
    """The mask variant's planes, top row first."""

    visibility: np.ndarray  # (h, w)
    spot: np.ndarray  # (h, w) the spot cone factor
    world: np.ndarray  # (h, w, 3)
    normal: np.ndarray  # (h, w, 3)
    covered: np.ndarray  # (h, w) bool


class Truth(NamedTuple):
    """What the shadow rays say, per pixel of a mask."""

    counted: np.ndarray  # pixels compared: covered, facing the light, inside its outer cone
    shadowed: np.ndarray  # ray hit something on the way to the light
    boundary: np.ndarray  # a 4-neighbour (counted) has the other truth
    distance: np.ndarray  # pixels from the nearest boundary pixel
    facing_away: int
    outside_cone: int


def render_mask(ctx: RenderContext, items: list[DrawItem], view: SceneView, **params: object) -> Mask:
    """The effect's mask variant at the view's size: visibility, world position and normal per pixel."""
    planes = [ctx.texture2d(view.size, 4, "f4", filter="nearest") for _ in range(3)]
    target = ctx.framebuffer(planes, ctx.renderbuffer(view.size, "depth24"))
    effect = ShadowEffect(ctx, {"output": "mask", **params})
    try:
        target.clear((0.0, 0.0, 0.0, 0.0))
        effect.render(items, view)
        data, world, normal = (plane.read()[::-1] for plane in planes)  # textures are bottom row first
    finally:
        effect.release()
        for obj in (target, target.depth, *planes):
            obj.release()
    return Mask(data[..., 0], data[..., 2], world[..., :3], normal[..., :3], data[..., 3] > 0.5)


def rays_blocked(rays: trimesh.Trimesh, origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """For each ray, whether it hits ``rays`` at all (in chunks of RAY_CHUNK)."""
    hits = np.zeros(len(origins), bool)
    for start in range(0, len(origins), RAY_CHUNK):
        end = start + RAY_CHUNK
        hits[start:end] = rays.ray.intersects_any(origins[start:end], directions[start:end])
    return hits


def _light_geometry(mask: Mask, light: SpotLight) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(unit direction to the light, unit normal, facing the light, inside the outer cone) per pixel."""
    to_light = np.asarray(light.position, float) - mask.world
    direction = to_light / np.maximum(np.linalg.norm(to_light, axis=-1, keepdims=True), 1e-12)
    n = mask.normal / np.maximum(np.linalg.norm(mask.normal, axis=-1, keepdims=True), 1e-12)
    facing = np.einsum("hwc,hwc->hw", n, direction) > 0.0
    cone = np.einsum("hwc,c->hw", -direction, light.direction) > np.cos(np.radians(light.outer_deg))
    return direction, n, facing, cone


def shadow_truth(mask: Mask, rays: trimesh.Trimesh, light: SpotLight, ray_eps: float = RAY_EPS) -> Truth:
    """Shadow rays from the mask's surface points toward the light."""
    direction, n, facing, cone = _light_geometry(mask, light)
    counted = mask.covered & facing & cone
    shadowed = np.zeros(counted.shape, bool)
    origins = mask.world[counted] + n[counted] * ray_eps
    shadowed[counted] = rays_blocked(rays, origins, direction[counted])
    boundary = np.zeros(counted.shape, bool)
    for axis in (0, 1):
        for step in (1, -1):
            differs = np.roll(shadowed, step, axis) != shadowed
            boundary |= counted & np.roll(counted, step, axis) & differs
    distance = ndimage.distance_transform_edt(~boundary)
    return Truth(counted, shadowed, boundary, distance, int((mask.covered & ~facing).sum()),
                 int((mask.covered & facing & ~cone).sum()))


def misclassified(mask: Mask, truth: Truth) -> np.ndarray:
    """Counted pixels whose shadowed/lit call disagrees with the rays."""
    return truth.counted & ((mask.visibility < 0.5) != truth.shadowed)


class Coverage(NamedTuple):
    """The lit fraction of each pixel from factor x factor shadow rays, where every sample is counted."""

    lit: np.ndarray  # (h, w) in [0, 1]
    valid: np.ndarray  # (h, w) bool: all samples counted (covered, facing the light, in the cone)


def coverage_truth(ctx: RenderContext, items: list[DrawItem], view: SceneView, rays: trimesh.Trimesh,
                   factor: int = 4, ray_eps: float = RAY_EPS) -> Coverage:
    """Shadow rays from a mask ``factor`` times the view's size, averaged over factor x factor blocks."""
    big = dataclasses.replace(view, size=(view.size[0] * factor, view.size[1] * factor))
    mask = render_mask(ctx, items, big, filter="none", map_size=1024)
    truth = shadow_truth(mask, rays, view.light, ray_eps)
    h, w = view.size[1], view.size[0]
    blocks = (h, factor, w, factor)
    lit = (truth.counted & ~truth.shadowed).reshape(blocks).mean(axis=(1, 3))
    valid = truth.counted.reshape(blocks).all(axis=(1, 3))
    return Coverage(lit, valid)


def shadow_errors(mask: Mask, truth: Truth, coverage: Coverage) -> dict[str, float]:
    """The benchmark's error figures of one mask, in percent of the pixels they concern (edge error 0..1).

    misclassified_pct: counted pixels whose call (visibility < 0.5) disagrees with the centre ray;
    light_leak_pct: of the pixels the coverage truth has fully shadowed, those rendered lit;
    acne_pct: of the fully lit pixels, those rendered shadowed;
    edge_error: mean |visibility - lit fraction| over the pixels the coverage truth has partly lit;
    coverage_error_pct: mean |visibility - lit fraction| over every counted pixel, in percent: one figure for
    wrong calls, leaks and soft edges alike (the Pareto front's error).
    """
    counted = truth.counted
    valid = counted & coverage.valid
    dark = counted & coverage.valid & (coverage.lit == 0.0)
    bright = counted & coverage.valid & (coverage.lit == 1.0)
    edge = counted & coverage.valid & (coverage.lit > 0.0) & (coverage.lit < 1.0)
    shadowed_call = mask.visibility < 0.5

    def pct(part: np.ndarray, whole: np.ndarray) -> float:
        return 100.0 * float(part.sum()) / max(int(whole.sum()), 1)

    return {
        "misclassified_pct": pct(misclassified(mask, truth), counted),
        "light_leak_pct": pct(dark & ~shadowed_call, dark),
        "acne_pct": pct(bright & shadowed_call, bright),
        "edge_error": float(np.abs(mask.visibility - coverage.lit)[edge].mean()) if edge.any() else 0.0,
        "coverage_error_pct": 100.0 * float(np.abs(mask.visibility - coverage.lit)[valid].mean()) if valid.any()
        else 0.0,
        "counted": int(counted.sum()),
        "edge_pixels": int(edge.sum()),
    }
