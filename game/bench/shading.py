"""Shading accuracy: the Phong and toon effects against the numpy references of game.bench.references.

Phong renders a sphere over a plane into a float target, compared per covered pixel with the ray-cast
reference; toon renders a sphere into an 8-bit target, where band-edge pixels may match the colour at light
terms +-BAND_EPS (as in tests/gl/test_toon.py). Figures: the share of covered pixels within 2/255, and the
largest error in 1/255 steps away from silhouettes (a pixel there may be covered by another surface in GL).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import trimesh
from scipy.ndimage import binary_dilation, binary_erosion

from game.bench.references import SpherePlane, Surface, hit_sphere, phong_reference, toon_agreement
from game.render.effects import create_effect
from game.render.effects.base import DrawItem, Material, SceneView, SpotLight
from game.render.math3d import look_at, perspective, translate
from game.render.ramps import diffuse_ramp, specular_ramp

if TYPE_CHECKING:
    from game.render.context import RenderContext

WITHIN = 2.0  # steps of 1/255
BAND_EPS = 0.005
PHONG_SCENE = SpherePlane(np.array([0.0, 0.7, 0.0]), 0.7, 2.5,
                          Surface(np.array([0.85, 0.3, 0.2]), np.full(3, 0.6), 24.0),
                          Surface(np.array([0.3, 0.6, 0.9]), np.full(3, 0.25), 8.0))
PHONG_LIGHT = SpotLight(position=np.array([1.6, 4.0, 2.4]), target=np.array([0.0, 0.2, 0.0]),
                        color=np.array([1.0, 0.95, 0.85]), inner_deg=18.0, outer_deg=30.0,
                        ambient=np.array([0.12, 0.12, 0.15]))
TOON_SURFACE = Surface(np.array([0.9, 0.45, 0.2]), np.full(3, 0.5), 24.0)
TOON_LIGHT = SpotLight(position=np.array([2.0, 3.0, 3.5]), target=np.zeros(3), inner_deg=14.0, outer_deg=22.0,
                       color=np.array([1.0, 0.95, 0.9]), ambient=np.array([0.15, 0.15, 0.2]))
TOON_FOV = 40.0


def _material(surface: Surface) -> Material:
    return Material(base_color=np.append(surface.base, 1.0), specular=surface.specular,
                    shininess=surface.shininess)


def _render(ctx: RenderContext, effect_name: str, params: dict, items: list[DrawItem], view: SceneView,
            dtype: str) -> np.ndarray:
    color = ctx.texture2d(view.size, 4, dtype, filter="nearest", label="bench:shading")
    depth = ctx.renderbuffer(view.size, "depth24")
    target = ctx.framebuffer([color], depth)
    effect = create_effect(ctx, effect_name, params)
    try:
        target.clear((0.0, 0.0, 0.0, 0.0))
        effect.render(items, view)
        return target.read(4, dtype)
    finally:
        effect.release()
        for obj in (target, depth, color):
            obj.release()


def phong_accuracy(ctx: RenderContext, size: tuple[int, int] = (256, 192)) -> dict[str, Any]:
    """Max error (1/255 steps) and share within 2/255 of the Phong frame over pixels both cover."""
    scene = PHONG_SCENE
    ball = trimesh.creation.icosphere(subdivisions=5, radius=scene.radius)
    h = scene.plane_half
    corners = np.array([[-h, 0, -h], [h, 0, -h], [h, 0, h], [-h, 0, h]], np.float64)
    meshes = [ctx.mesh({"in_position": ball.vertices, "in_normal": ball.vertices / scene.radius}, ball.faces),
              ctx.mesh({"in_position": corners, "in_normal": np.tile([0.0, 1.0, 0.0], (4, 1))},
                       np.array([[0, 2, 1], [0, 3, 2]]))]
    eye = np.array([0.4, 1.6, 4.2])
    view = SceneView(look_at(eye, np.array([0.0, 0.45, 0.0])), perspective(45.0, size[0] / size[1], 0.1, 50.0),
                     eye, size, 0.0, PHONG_LIGHT)
    items = [DrawItem(meshes[0], translate(*scene.center), _material(scene.sphere)),
             DrawItem(meshes[1], np.eye(4), _material(scene.plane))]
    try:
        frame = _render(ctx, "phong", {}, items, view, "f4")
    finally:
        for mesh in meshes:
            mesh.release()
    expected, covered, sphere = phong_reference(view, scene)
    both = covered & (frame[..., 3] > 0.5)
    error = np.abs(frame[..., :3] - expected).max(axis=-1) * 255.0
    labels = covered.astype(int) + sphere  # 0 background, 1 plane, 2 sphere
    change = np.zeros(labels.shape, bool)
    for axis in (0, 1):
        change |= np.diff(labels, axis=axis, prepend=np.take(labels, [0], axis=axis)) != 0
    interior = both & ~binary_dilation(change, iterations=1)
    return {"effect": "phong", "pixels": int(both.sum()), "max_error_255": float(error[interior].max()),
            "within_2_pct": 100.0 * float((error[both] <= WITHIN).mean()),
            "silhouette_pixels": int((both & ~interior).sum()), "finite": bool(np.isfinite(frame).all())}


def toon_accuracy(ctx: RenderContext, size: tuple[int, int] = (256, 256), bands: int = 3) -> dict[str, Any]:
    """Max error (1/255 steps) and share within 2/255 of a toon sphere, band edges resolved as in the test."""
    ramps = (diffuse_ramp(bands), specular_ramp(2))
    ball = trimesh.creation.icosphere(subdivisions=4, radius=1.0)
    mesh = ctx.mesh({"in_position": ball.vertices, "in_normal": ball.vertex_normals}, ball.faces)
    eye = np.array([0.0, 0.3, 4.0])
    view = SceneView(look_at(eye, np.zeros(3)), perspective(TOON_FOV, size[0] / size[1], 0.5, 50.0), eye, size,
                     0.0, TOON_LIGHT)
    params = {"diffuse_ramp": ramps[0], "specular_ramp": ramps[1], "outline_width_px": 0.0}
    try:
        image = _render(ctx, "toon", params, [DrawItem(mesh, np.eye(4), _material(TOON_SURFACE))], view, "u1")
    finally:
        mesh.release()
    p, n, hit = hit_sphere(view, np.zeros(3), 1.0, TOON_FOV)
    agreement = toon_agreement(image[..., :3], p, n, hit, view, ramps, TOON_SURFACE, WITHIN / 255.0, BAND_EPS)
    interior = binary_erosion(hit, iterations=1)
    inner = toon_agreement(image[..., :3], p, n, interior, view, ramps, TOON_SURFACE, WITHIN / 255.0, BAND_EPS)
    return {"effect": "toon", "pixels": agreement.covered, "max_error_255": inner.max_error * 255.0,
            "within_2_pct": 100.0 * agreement.fraction, "band_edge_pixels": agreement.band_edge,
            "silhouette_pixels": agreement.covered - inner.covered}
