"""How a stage frames its dancer along the camera's path: size, place, lanes, occlusion and light. GL-free.

For song times over one camera cycle, the dancer's skinned body (posed by each of the given motions) and its
mat are projected through the matrices the renderer draws with (``stage_view``, framed for one or two
players), and measured:

- size: the body's projected height over the frame's (the smallest over the motions);
- place: the box around body and mat inside the frame, and its clearance in pixels to the arrow lanes (the
  caller gives the lanes as pixel intervals across the width: the screens own their layout);
- occlusion: rays from the camera to sample points of the body and to the mat's panels, against every stage
  model (trimesh), hit before they arrive; and whether the mat lies on the stage's surface, not under it;
- light: a point is lit when the spot's cone factor there is at least ``LIT_SPOT`` and its ray to the light
  is clear of the stage's shadow casters; and the camera sees the lit side when the directions from the
  dancer to the light and to the camera, on the ground, are less than 90 degrees apart.

``Composition.problems()`` lists what breaks the rules (the thresholds below); docs/STAGES.md has the bundled
stages' figures, ``run_game.py stages --composition`` prints them for any stage.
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
# What a stage must give its dancer at every sampled time (``problems``):
MIN_HEIGHT = 0.25  # of the frame's height, times the lens's zoom (below 1 for two players on narrow frames)
MIN_CLEARANCE_PX = 4.0  # between the box around body and mat and every lane
MAX_OCCLUDED = 0.05  # of the body's samples hidden by the stage
MIN_LIT = 0.9  # of the body's samples lit
MAX_FACING_DEG = 60.0  # the dancer turned from the camera at most this much
MAX_LIGHT_SIDE_DEG = 90.0  # the camera on the lit side
RAY_EPS = 0.02  # metres: a ray ends (or starts) this far before its point, off the surface it starts on
SAMPLE_EVERY = 23  # every k-th body vertex is an occlusion and light sample (about 130 of ~3000)


@dataclass(frozen=True)
class Composition:
    """What the camera makes of the dancer at each of ``times`` (arrays over the times)."""

    stage: str
    size: tuple[int, int]
    times: np.ndarray
    zoom: dict[int, float]  # players -> the lens's zoom on this frame (CameraDesc.lens)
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

    def problems(self) -> list[str]:
        """What breaks the rules above, one line each naming the stage, the layout and the worst time."""
        out = []

        def check(bad: np.ndarray, what: str, values: np.ndarray, unit: str = "", low: bool = True) -> None:
            if bad.any():
                k = int(np.argmin(values) if low else np.argmax(values))
                out.append(f"{self.stage} {self.size[0]}x{self.size[1]}: {what} ({values[k]:.3g}{unit} at "
                           f"t = {self.times[k]:.1f} s; {int(bad.sum())} of {len(bad)} times)")

        for players, box in self.boxes.items():
            least = MIN_HEIGHT * self.zoom[players]
            check(self.height[players] < least, f"{players}P dancer under {least:.3g} of the frame's height",
                  self.height[players])
            outside = np.maximum.reduce([-box[:, 0], -box[:, 1], box[:, 2] - self.size[0], box[:, 3] - self.size[1]])
            check(~self.inside(players), f"{players}P dancer or mat out of the frame", outside, " px", low=False)
            check(self.clearance[players] < MIN_CLEARANCE_PX, f"{players}P dancer or mat under a lane",
                  self.clearance[players], " px clear")
        check(self.occluded > MAX_OCCLUDED, "dancer hidden by the stage", self.occluded, low=False)
        check(self.mat_occluded > 0, "mat's panels hidden by the stage", self.mat_occluded, low=False)
        check(self.lit < MIN_LIT, "dancer in shadow or outside the light's cone", self.lit)
        check(self.facing_deg > MAX_FACING_DEG, "dancer turned away from the camera", self.facing_deg, " deg",
              low=False)
        check(self.light_side_deg > MAX_LIGHT_SIDE_DEG, "camera on the dancer's unlit side", self.light_side_deg,
              " deg", low=False)
        if self.mat_above < 0:
            out.append(f"{self.stage}: the mat is buried {-self.mat_above:.3f} m under the stage's surface")
        return out


class Body:
    """The figure's vertices in its joints' frames, skinned by a batch of poses (as ``DancerFigure`` does)."""

    def __init__(self) -> None:
        parts = body_parts()
        self.rest = np.concatenate([part[0] for _, _, part in parts]).astype(np.float64)
        joint = np.concatenate([np.full(len(part[0]), joint_index(j)) for j, _, part in parts])
        self.runs = [(int(j), np.flatnonzero(joint == j)) for j in np.unique(joint)]

    def posed(self, world: np.ndarray, placement: np.ndarray) -> np.ndarray:
        """(T, V, 3) stage positions for joint matrices ``world`` (T, J, 4, 4) under ``placement``."""
        m = placement @ world
        out = np.empty((len(world), len(self.rest), 3))
        for j, index in self.runs:
            out[:, index] = self.rest[index] @ m[:, j, :3, :3].transpose(0, 2, 1) + m[:, j, None, :3, 3]
        return out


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
    """(pixels (…, 2), x right and y down, clip w (…)) of world ``points`` (…, 3) through ``view_proj`` (4, 4),
    or one matrix per leading index of ``points`` ((T, 4, 4) for points (T, N, 3))."""
    view_proj = np.asarray(view_proj, np.float64)
    if view_proj.ndim == 3:
        clip = points @ view_proj[:, :, :3].transpose(0, 2, 1) + view_proj[:, None, :, 3]
    else:
        clip = points @ view_proj[:, :3].T + view_proj[:, 3]
    w = clip[..., 3]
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


def hidden(mesh: trimesh.Trimesh, points: np.ndarray, eyes: np.ndarray) -> np.ndarray:
    """For each point (…, 3), whether the ray to it from its eye (``eyes`` broadcast against ``points``) hits
    ``mesh`` before it arrives."""
    points = np.asarray(points, np.float64)
    eyes = np.broadcast_to(np.asarray(eyes, np.float64), points.shape).reshape(-1, 3)
    shape, points = points.shape[:-1], points.reshape(-1, 3)
    out = np.zeros(len(points), bool)
    if len(mesh.faces) and len(points):
        ray = points - eyes
        distance = np.linalg.norm(ray, axis=1)
        where, index, _ = mesh.ray.intersects_location(eyes, ray / np.maximum(distance, 1e-12)[:, None],
                                                       multiple_hits=False)
        if len(index):
            out[index] = np.linalg.norm(where - eyes[index], axis=1) < distance[index] - RAY_EPS
    return out.reshape(shape)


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
    frames = {players: [stage_view(descriptor, light, float(t), size, players=players) for t in times]
              for players in lanes}
    views = {players: np.array([v.proj @ v.view for v in frame]) for players, frame in frames.items()}
    eyes = np.array([v.camera_position for v in next(iter(frames.values()))])
    n = len(times)
    height = {p: np.full(n, np.inf) for p in lanes}
    boxes = {p: np.tile([np.inf, np.inf, -np.inf, -np.inf], (n, 1)) for p in lanes}
    in_front = np.ones(n, bool)
    occluded, lit, spot = np.zeros(n), np.ones(n), np.ones(n)
    for motion in motions:
        points = body.posed(motion.pose_batch(times).world, placement)  # (T, V, 3)
        samples = points[:, ::SAMPLE_EVERY]
        seen = np.concatenate([points, np.broadcast_to(corners, (n, *corners.shape))], axis=1)
        for players, view_proj in views.items():
            px, w = project(view_proj, seen, size)
            in_front &= (w > descriptor.camera.near).all(axis=1)
            box = boxes[players]
            box[:, :2] = np.minimum(box[:, :2], px.min(axis=1))
            box[:, 2:] = np.maximum(box[:, 2:], px.max(axis=1))
            body_y = px[:, : points.shape[1], 1]
            height[players] = np.minimum(height[players], np.ptp(body_y, axis=1) / size[1])
        occluded = np.maximum(occluded, hidden(scene, samples, eyes[:, None]).mean(axis=1))
        cone = spot_factor(light, samples)
        shadowed = hidden(casters, samples, np.asarray(light.position, np.float64))
        lit = np.minimum(lit, ((cone >= LIT_SPOT) & ~shadowed).mean(axis=1))
        spot = np.minimum(spot, cone.min(axis=1))
    mat_occluded = hidden(scene, np.broadcast_to(panels, (n, *panels.shape)), eyes[:, None]).mean(axis=1)
    mat_top = np.concatenate([panels, corners + (panels[:, 1].max() - corners[:, 1].max()) * np.array([0, 1, 0])])
    mat_above = float((mat_top[:, 1] - surface_below(scene, mat_top)).min())
    centre = placement[:3, 3]
    facing = np.broadcast_to(placement[:3, 2], eyes.shape)
    clearance = {p: _clearance(boxes[p], lanes[p]) for p in lanes}
    aspect = size[0] / max(size[1], 1)
    zoom = {p: descriptor.camera.lens(p, aspect)[1] for p in lanes}
    return Composition(descriptor.name, (int(size[0]), int(size[1])), times, zoom, height, boxes, clearance, in_front,
                       occluded, mat_occluded, lit, spot, ground_angle_deg(facing, eyes - centre),
                       ground_angle_deg(np.broadcast_to(np.asarray(light.position) - centre, eyes.shape),
                                        eyes - centre), mat_above)


def _clearance(boxes: np.ndarray, lanes: Sequence[tuple[float, float]]) -> np.ndarray:
    """Pixels between each box's x extent and the nearest lane (negative: the box reaches under a lane)."""
    gaps = [np.maximum(left - boxes[:, 2], boxes[:, 0] - right) for left, right in lanes]
    return np.min(gaps, axis=0) if gaps else np.full(len(boxes), np.inf)
