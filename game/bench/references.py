"""Numpy references for the Phong and toon effects: exact spheres and planes ray-cast per pixel, shaded in float64.

Shared by tests/gl/test_phong.py, tests/gl/test_toon.py and the benchmark's shading accuracy. The lighting is
written out here, independently of the shaders (lighting.glsl, toon.frag), so agreement means something.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from game.render.effects.base import SceneView, SpotLight
from game.render.ramps import ramp_lookup


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


@dataclass(frozen=True)
class Surface:
    """A reference material: linear RGB base colour, specular colour and exponent."""

    base: np.ndarray
    specular: np.ndarray
    shininess: float


@dataclass(frozen=True)
class SpherePlane:
    """A sphere resting over the square ``|x|, |z| <= plane_half`` of the plane y = 0, each with its surface."""

    center: np.ndarray
    radius: float
    plane_half: float
    sphere: Surface
    plane: Surface


# ---- Phong (world space) ---------------------------------------------------------------------------------


def pixel_rays(view: SceneView) -> tuple[np.ndarray, np.ndarray]:
    """World-space origin and unit direction of the ray through each pixel centre, (H, W, 3), top row first."""
    w, h = view.size
    x = (np.arange(w) + 0.5) / w * 2.0 - 1.0
    y = 1.0 - (np.arange(h) + 0.5) / h * 2.0
    ndc_x, ndc_y = np.meshgrid(x, y)
    inverse = np.linalg.inv(view.proj @ view.view)
    points = []
    for z in (-1.0, 1.0):
        clip = np.stack([ndc_x, ndc_y, np.full_like(ndc_x, z), np.ones_like(ndc_x)], axis=-1) @ inverse.T
        points.append(clip[..., :3] / clip[..., 3:])
    direction = points[1] - points[0]
    return points[0], direction / np.linalg.norm(direction, axis=-1, keepdims=True)


def phong_reference(view: SceneView, scene: SpherePlane) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(RGB in 0..1, covered mask, sphere mask) from ray-casting the exact sphere and plane, shaded with Phong."""
    origin, d = pixel_rays(view)
    oc = origin - scene.center  # sphere: |o + t d - c|^2 = r^2, nearest positive root
    b = (oc * d).sum(-1)
    disc = b * b - ((oc * oc).sum(-1) - scene.radius ** 2)
    t_sphere = np.where(disc >= 0, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
    t_sphere = np.where(t_sphere > 0, t_sphere, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):  # plane y = 0 inside the square
        t_plane = np.where(np.abs(d[..., 1]) > 1e-12, -origin[..., 1] / d[..., 1], np.inf)
    hit = origin + np.where(np.isfinite(t_plane), t_plane, 0)[..., None] * d
    half = scene.plane_half
    inside = (np.abs(hit[..., 0]) <= half) & (np.abs(hit[..., 2]) <= half) & (t_plane > 0)
    t_plane = np.where(inside, t_plane, np.inf)
    on_sphere = t_sphere < t_plane
    t = np.minimum(t_sphere, t_plane)
    covered = np.isfinite(t)
    p = origin + np.where(covered, t, 0)[..., None] * d
    normal = np.where(on_sphere[..., None], (p - scene.center) / scene.radius, np.array([0.0, 1.0, 0.0]))
    color = np.zeros(p.shape)
    for mask, surface in ((on_sphere & covered, scene.sphere), (~on_sphere & covered, scene.plane)):
        color[mask] = phong_shade(p[mask], normal[mask], view.camera_position, surface, view.light)
    return color, covered, on_sphere & covered


def phong_shade(p: np.ndarray, n: np.ndarray, eye: np.ndarray, surface: Surface, light: SpotLight) -> np.ndarray:
    """Phong with one spotlight: ambient*base + spot*light*(base*max(N.L,0) + ks*max(R.V,0)^shininess)."""
    to_light = _unit(light.position - p)
    to_eye = _unit(eye - p)
    n_dot_l = (n * to_light).sum(-1)
    mirrored = 2.0 * n_dot_l[:, None] * n - to_light  # the light direction reflected about the normal
    r_dot_v = np.where(n_dot_l > 0, np.maximum((mirrored * to_eye).sum(-1), 0.0), 0.0)
    axis = _unit(light.target - light.position)
    cos_angle = (_unit(p - light.position) * axis).sum(-1)
    cos_inner, cos_outer = math.cos(math.radians(light.inner_deg)), math.cos(math.radians(light.outer_deg))
    x = np.clip((cos_angle - cos_outer) / (cos_inner - cos_outer), 0.0, 1.0)
    spot = x * x * (3.0 - 2.0 * x)  # soft cone edge (smoothstep)
    highlight = np.where(r_dot_v > 0, r_dot_v ** surface.shininess, 0.0)
    direct = surface.base * np.maximum(n_dot_l, 0.0)[:, None] + surface.specular * highlight[:, None]
    rgb = light.ambient * surface.base + light.color * direct * spot[:, None]
    return np.clip(rgb, 0.0, 1.0)


# ---- toon (eye space) ------------------------------------------------------------------------------------


def eye_rays(view: SceneView, fov: float) -> np.ndarray:
    """Unnormalised eye-space directions through each pixel centre, (h, w, 3), top row first."""
    width, height = view.size
    t = math.tan(math.radians(fov) / 2.0)
    x = ((np.arange(width) + 0.5) / width * 2.0 - 1.0) * t * width / height
    y = (1.0 - (np.arange(height) + 0.5) / height * 2.0) * t
    xx, yy = np.meshgrid(x, y)
    return np.stack([xx, yy, -np.ones_like(xx)], axis=-1)


def hit_sphere(view: SceneView, center: np.ndarray, radius: float,
               fov: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eye-space hit points, normals and the hit mask of a sphere."""
    d = _unit(eye_rays(view, fov))
    c = (view.view @ np.append(center, 1.0))[:3]
    b = d @ c
    disc = b * b - (c @ c - radius * radius)
    hit = disc > 0
    t = b - np.sqrt(np.where(hit, disc, 0.0))
    p = d * t[..., None]
    return p, (p - c) / radius, hit


def hit_plane(view: SceneView, half: float, fov: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eye-space hit points, normals and the hit mask of the y = 0 square of half size ``half``."""
    d = eye_rays(view, fov)
    origin = (view.view @ [0.0, 0.0, 0.0, 1.0])[:3]
    normal = view.view[:3, :3] @ [0.0, 1.0, 0.0]
    denom = d @ normal
    t = (origin @ normal) / np.where(np.abs(denom) > 1e-12, denom, 1e-12)
    p = d * t[..., None]
    world = (np.linalg.inv(view.view) @ np.concatenate([p, np.ones_like(t)[..., None]], -1)[..., None])[..., 0]
    hit = (t > 0) & (np.abs(world[..., 0]) <= half) & (np.abs(world[..., 2]) <= half)
    return p, np.broadcast_to(normal, p.shape), hit


def reference_light(light: SpotLight, view: np.ndarray) -> dict:
    """The spotlight in eye space, computed here rather than by the effect under test."""
    direction = view[:3, :3] @ (light.target - light.position)
    return {"u_light_pos_eye": (view @ np.append(light.position, 1.0))[:3],
            "u_light_dir_eye": direction / np.linalg.norm(direction),
            "u_light_color": light.color, "u_ambient": light.ambient,
            "u_light_cos_inner": math.cos(math.radians(light.inner_deg)),
            "u_light_cos_outer": math.cos(math.radians(light.outer_deg))}


def light_terms(p: np.ndarray, n: np.ndarray, uniforms: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """max(N.L, 0), max(R.V, 0) (0 where N.L <= 0) and the spot factor, as in lighting.glsl."""
    n = _unit(n)
    to_light = _unit(uniforms["u_light_pos_eye"] - p)
    v = _unit(-p)
    nl = np.sum(n * to_light, -1)
    r = 2.0 * nl[..., None] * n - to_light
    rv = np.where(nl > 0, np.maximum(np.sum(r * v, -1), 0.0), 0.0)
    c = np.sum(_unit(p - uniforms["u_light_pos_eye"]) * uniforms["u_light_dir_eye"], -1)
    span = max(uniforms["u_light_cos_inner"] - uniforms["u_light_cos_outer"], 1e-6)
    x = np.clip((c - uniforms["u_light_cos_outer"]) / span, 0.0, 1.0)
    return np.maximum(nl, 0.0), rv, x * x * (3.0 - 2.0 * x)


def toon_shade(nl: np.ndarray, rv: np.ndarray, spot: np.ndarray, ramps: tuple[np.ndarray, np.ndarray],
               uniforms: dict, surface: Surface) -> np.ndarray:
    """The toon colour (toon.frag's equations) for given light terms."""
    diffuse, specular = ramps
    u_d = nl * spot
    spec = np.where(rv > 0, np.power(np.maximum(rv, 0.0), max(surface.shininess, 1.0)), 0.0)
    band_d = ramp_lookup(diffuse, u_d)
    band_s = ramp_lookup(specular, spec * spot)
    lit = ((u_d > 0) & (band_d.max(-1) > 0))[..., None]
    direct = uniforms["u_light_color"] * (surface.base * band_d + surface.specular * band_s * lit)
    return np.clip(uniforms["u_ambient"] * surface.base + direct, 0.0, 1.0)


@dataclass(frozen=True)
class ToonAgreement:
    """How a toon image agrees with the reference over the covered pixels."""

    fraction: float  # share of covered pixels within the tolerance of one candidate colour
    covered: int
    band_edge: int  # pixels whose candidates differ (their light terms lie near a band boundary)
    max_error: float  # largest distance (0..1) of a pixel to its nearest candidate


def toon_agreement(image: np.ndarray, p: np.ndarray, n: np.ndarray, hit: np.ndarray, view: SceneView,
                   ramps: tuple[np.ndarray, np.ndarray], surface: Surface, tolerance: float,
                   band_eps: float) -> ToonAgreement:
    """Compare an 8-bit image with the reference, letting band-edge pixels match the colour at terms +-eps."""
    uniforms = reference_light(view.light, view.view)
    nl, rv, spot = light_terms(p[hit], n[hit], uniforms)
    got = image[hit].astype(float) / 255.0
    candidates = []
    for dn in (-band_eps, 0.0, band_eps):
        for dr in (-band_eps, 0.0, band_eps):
            for ds in (-band_eps, 0.0, band_eps):
                candidates.append(toon_shade(np.clip(nl + dn, 0, 1) * (nl > 0), np.clip(rv + dr, 0, 1) * (rv > 0),
                                             np.clip(spot + ds, 0, 1), ramps, uniforms, surface))
    candidates = np.stack(candidates)
    nearest = np.abs(candidates - got[None]).max(-1).min(0)
    ambiguous = np.abs(candidates - candidates[13:14]).max(-1).max(0) > tolerance  # 13 = the exact terms
    return ToonAgreement(float((nearest <= tolerance).mean()), int(hit.sum()), int(ambiguous.sum()),
                         float(nearest.max()) if nearest.size else 0.0)
