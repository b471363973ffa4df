"""How a stage frames its dancer along the camera's path: size, place, lanes, occlusion and light. GL-free.

For song times over one camera cycle, the dancer's skinned body (posed by each of the given motions) and its
mat are projected through the matrices the renderer draws with (``stage_view``, framed for one or two
players), and measured:

- size: the body's projected height over the frame's (the smallest over the motions);
- place: the box around body and mat inside the frame, and its clearance in pixels to the arrow lanes (the
  caller gives the lanes as pixel intervals across the width: the screens own their layout);
- occlusion: rays from the camera to sample points of the body and to the mat's panels, against every stage
  model (trimesh), hit before they arrive;
- light: a point is lit when the spot's cone factor there is at least ``LIT_SPOT`` and its ray to the light
  is clear of the stage's shadow casters; and the camera sees the lit side when the directions from the
  dancer to the light and to the camera, on the ground, are less than 90 degrees apart.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import trimesh

from game.dancer.geometry import body_parts, mat_parts
from game.dancer.layout import placement_of
from game.dancer.skeleton import joint_index
from game.render.stage_renderer import spot_light, stage_view
from game.stages.model import load_model

if TYPE_CHECKING:
    from game.dancer.motion import DancerMotion
    from game.render.effects.base import SpotLight
    from game.stages.stage import StageDescriptor

Lanes = Mapping[int, Sequence[tuple[float, float]]]  # players -> the lanes' pixel intervals across the width
LIT_SPOT = 0.5  # the cone factor a lit point needs (1 inside the inner cone, 0 outside the outer)
RAY_EPS = 0.02  # metres: a ray ends (or starts) this far before its point, off the surface it starts on
SAMPLE_EVERY = 23  # every k-th body vertex is an occlusion and light sample (about 130 of ~3000)


@dataclass(frozen=True)
class Composition:
    """What the camera makes of the dancer at each of ``times`` (arrays over the times)."""

    stage: str
    size: tuple[int, int]
    times: np.ndarray
    height: dict[int, np.ndarray]  # players -> the body's projected height / the frame's (least over motions)
    boxes: dict[int, np.ndarray]  # players -> (T, 4) x0, y0, x1, y1 pixels (y down) around body and mat
    clearance: dict[int, np.ndarray]  # players -> pixels from the box to the nearest lane (< 0: under one)
    in_front: np.ndarray  # every point in front of the camera's near plane
    occluded: np.ndarray  # fraction of the body's samples hidden by the stage
    mat_occluded: np.ndarray  # fraction of the mat's panel samples hidden by the stage
    lit: np.ndarray  # fraction of the body's samples lit (cone and shadow)
    spot: np.ndarray  # the smallest cone factor over the body's samples
    facing_deg: np.ndarray  # angle between the way the dancer faces and the way to the camera, on the ground
    light_side_deg: np.ndarray  # angle between the ways to the light and to the camera, on the ground
    mat_above: float  # metres from the stage's surface up to the mat's panel tops, the least of its samples

    def inside(self, players: int) -> np.ndarray:
        """Whether the box lies inside the frame (and in front of the camera) at each time."""
        box, (w, h) = self.boxes[players], self.size
        return self.in_front & (box[:, 0] >= 0) & (box[:, 1] >= 0) & (box[:, 2] <= w) & (box[:, 3] <= h)

    def figures(self) -> dict[str, float]:
        """The worst case of each measure over the path (clearances per player count)."""
        out = {"max_occluded": float(self.occluded.max()),
               "max_mat_occluded": float(self.mat_occluded.max()), "min_lit": float(self.lit.min()),
               "min_spot": float(self.spot.min()), "max_facing_deg": float(self.facing_deg.max()),
               "max_light_side_deg": float(self.light_side_deg.max()), "mat_above_m": self.mat_above}
        for players, clear in self.clearance.items():
            out[f"min_height_{players}p"] = float(self.height[players].min())
            out[f"min_clearance_{players}p"] = float(clear.min())
            out[f"inside_{players}p"] = float(self.inside(players).mean())
        return out


class Body:
    """The figure's vertices in its joints' frames, skinned by a batch of poses (as ``DancerFigure`` does)."""

    def __init__(self) -> None:
        parts = body_parts()
        self.rest = np.concatenate([part[0] for _, _, part in parts]).astype(np.float64)
        self.joint = np.concatenate([np.full(len(part[0]), joint_index(j)) for j, _, part in parts])

    def posed(self, world: np.ndarray, placement: np.ndarray) -> np.ndarray:
        """(T, V, 3) stage positions for joint matrices ``world`` (T, J, 4, 4) under ``placement``."""
        m = placement[None, None] @ world[:, self.joint]  # (T, V, 4, 4)
        return np.einsum("tvij,vj->tvi", m[..., :3, :3], self.rest) + m[..., :3, 3]


def mat_samples(placement: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the corners of the mat's base top (4, 3), the centres of its four panels' tops (4, 3)) on the stage."""
    parts = {name: part[0] for name, part in mat_parts()}
    base = parts["base"]
    corners = np.unique(base[np.isclose(base[:, 1], base[:, 1].max())], axis=0)
    panels = np.array([[p[:, 0].mean(), p[:, 1].max(), p[:, 2].mean()]
                       for p in (parts[f"panel{k}"] for k in range(4))])
    return _apply(placement, corners), _apply(placement, panels)


def _apply(m: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ m[:3, :3].T + m[:3, 3]


def project(view_proj: np.ndarray, points: np.ndarray, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """(pixels (…, 2), x right and y down, clip w (…)) of world ``points`` (…, 3)."""
    clip = points @ view_proj[:3, :3].T + view_proj[:3, 3]
    w = points @ view_proj[3, :3] + view_proj[3, 3]
    ndc = clip[..., :2] / np.where(np.abs(w) < 1e-9, 1e-9, w)[..., None]
    return np.stack([(ndc[..., 0] + 1) * size[0] / 2, (1 - ndc[..., 1]) * size[1] / 2], axis=-1), w


def stage_mesh(descriptor: StageDescriptor, casters_only: bool = False) -> trimesh.Trimesh:
    """Every model of the stage (or only its shadow casters) placed in the stage, as one mesh for rays."""
    parts = []
    for ref in descriptor.models:
        if casters_only and not ref.casts_shadow:
            continue
        for part in load_model(ref.path).meshes:
            mesh = trimesh.Trimesh(part.positions, np.asarray(part.indices).reshape(-1, 3), process=False)
            mesh.apply_transform(ref.matrix() @ part.transform)
            parts.append(mesh)
    return trimesh.util.concatenate(parts) if parts else trimesh.Trimesh()


def hidden(mesh: trimesh.Trimesh, points: np.ndarray, eye: np.ndarray) -> np.ndarray:
    """For each point, whether the ray from ``eye`` to it hits ``mesh`` before it arrives."""
    points = np.asarray(points, np.float64).reshape(-1, 3)
    if not len(mesh.faces) or not len(points):
        return np.zeros(len(points), bool)
    ray = points - eye
    distance = np.linalg.norm(ray, axis=1)
    directions = ray / np.maximum(distance, 1e-12)[:, None]
    where, index, _ = mesh.ray.intersects_location(np.tile(eye, (len(points), 1)), directions, multiple_hits=False)
    out = np.zeros(len(points), bool)
    if len(index):
        out[index] = np.linalg.norm(where - eye, axis=1) < distance[index] - RAY_EPS
    return out


def surface_below(mesh: trimesh.Trimesh, points: np.ndarray, above: float = 0.5) -> np.ndarray:
    """The height of the first surface of ``mesh`` below ``above`` metres over each point (-inf: none)."""
    points = np.asarray(points, np.float64).reshape(-1, 3)
    origins = points + [0.0, above, 0.0]
    down = np.tile([0.0, -1.0, 0.0], (len(points), 1))
    where, index, _ = mesh.ray.intersects_location(origins, down, multiple_hits=False)
    out = np.full(len(points), -np.inf)
    out[index] = where[:, 1]
    return out


def spot_factor(light: SpotLight, points: np.ndarray) -> np.ndarray:
    """The shaders' cone factor (``spot_factor`` of shaders/common/lighting.glsl) at world ``points``."""
    to_point = points - np.asarray(light.position, np.float64)
    c = to_point @ light.direction / np.maximum(np.linalg.norm(to_point, axis=-1), 1e-12)
    cos_inner, cos_outer = np.cos(np.radians([light.inner_deg, light.outer_deg]))
    x = np.clip((c - cos_outer) / max(cos_inner - cos_outer, 1e-6), 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def ground_angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between directions ``a`` and ``b`` (…, 3) projected on the ground (xz), degrees."""
    a, b = np.asarray(a, np.float64)[..., [0, 2]], np.asarray(b, np.float64)[..., [0, 2]]
    c = (a * b).sum(axis=-1) / np.maximum(np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1), 1e-12)
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


def path_times(descriptor: StageDescriptor, samples: int = 96) -> np.ndarray:
    """``samples`` song times spread over one cycle of the stage's camera (at least 60 s when it is fixed)."""
    start, length = descriptor.camera.cycle()
    return start + (length if length > 0 else 60.0) * np.arange(samples) / samples


def compose(descriptor: StageDescriptor, motions: Sequence[DancerMotion], size: tuple[int, int], lanes: Lanes,
            times: np.ndarray | None = None) -> Composition:
    """Measure the stage's framing of its dancer (danced by each of ``motions``) at ``times`` (default: one
    camera cycle), for each player count in ``lanes``."""
    times = path_times(descriptor) if times is None else np.asarray(times, np.float64)
    light = spot_light(descriptor)
    placement = placement_of(descriptor.dancer)
    scene, casters = stage_mesh(descriptor), stage_mesh(descriptor, casters_only=True)
    corners, panels = mat_samples(placement)
    body = Body()
    views = {players: [stage_view(descriptor, light, float(t), size, players=players) for t in times]
             for players in lanes}
    first = next(iter(views.values()))
    eyes = np.array([v.camera_position for v in first])
    n = len(times)
    height = {p: np.full(n, np.inf) for p in lanes}
    boxes = {p: np.tile([np.inf, np.inf, -np.inf, -np.inf], (n, 1)) for p in lanes}
    in_front = np.ones(n, bool)
    occluded, lit, spot = np.zeros(n), np.ones(n), np.ones(n)
    for motion in motions:
        points = body.posed(motion.pose_batch(times).world, placement)  # (T, V, 3)
        samples = points[:, ::SAMPLE_EVERY]
        for players, frames in views.items():
            for k, view in enumerate(frames):
                px, w = project(view.proj @ view.view, np.concatenate([points[k], corners]), size)
                in_front[k] &= bool((w > descriptor.camera.near).all())
                box = np.r_[px.min(axis=0), px.max(axis=0)]
                boxes[players][k] = np.r_[np.minimum(boxes[players][k, :2], box[:2]),
                                          np.maximum(boxes[players][k, 2:], box[2:])]
                body_px = px[: len(points[k]), 1]
                height[players][k] = min(height[players][k], float(body_px.max() - body_px.min()) / size[1])
        for k in range(n):
            occluded[k] = max(occluded[k], float(hidden(scene, samples[k], eyes[k]).mean()))
            cone = spot_factor(light, samples[k])
            shadowed = hidden(casters, samples[k], np.asarray(light.position, np.float64))
            lit[k] = min(lit[k], float(((cone >= LIT_SPOT) & ~shadowed).mean()))
            spot[k] = min(spot[k], float(cone.min()))
    mat_occluded = np.array([hidden(scene, panels, eye).mean() for eye in eyes])
    mat_top = np.concatenate([panels, corners + (panels[:, 1].max() - corners[:, 1].max()) * np.array([0, 1, 0])])
    mat_above = float((mat_top[:, 1] - surface_below(scene, mat_top)).min())
    centre = placement[:3, 3]
    facing = np.broadcast_to(placement[:3, 2], eyes.shape)
    clearance = {p: _clearance(boxes[p], lanes[p]) for p in lanes}
    return Composition(descriptor.name, (int(size[0]), int(size[1])), times, height, boxes, clearance, in_front,
                       occluded, mat_occluded, lit, spot, ground_angle_deg(facing, eyes - centre),
                       ground_angle_deg(np.broadcast_to(np.asarray(light.position) - centre, eyes.shape),
                                        eyes - centre), mat_above)


def _clearance(boxes: np.ndarray, lanes: Sequence[tuple[float, float]]) -> np.ndarray:
    """Pixels between each box's x extent and the nearest lane (negative: the box reaches under a lane)."""
    gaps = [np.maximum(left - boxes[:, 2], boxes[:, 0] - right) for left, right in lanes]
    return np.min(gaps, axis=0) if gaps else np.full(len(boxes), np.inf)
