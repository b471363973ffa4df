"""The benchmark's shadow scenes: a synthetic one and a stage (Stonehenge), each with a mesh for shadow rays.

The synthetic scene is the shadow ground-truth test's (a ground quad, a floating box and sphere under a side
spotlight) plus a pillar standing on the ground, whose contact shadow shows peter-panning. A stage scene takes
the items and camera of a StageRenderer and concatenates its meshes, placed, for the rays.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import trimesh

from game.render import math3d
from game.render.effects.base import DrawItem, Material, SceneView, SpotLight
from game.stages.model import load_model

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.textures import Framebuffer
    from game.stages.stage import StageDescriptor

SYNTHETIC_LIGHT = SpotLight(position=np.array([6.0, 7.0, 2.5]), target=np.zeros(3), inner_deg=35.0,
                            outer_deg=45.0, near=1.0, far=30.0)
SYNTHETIC_EYE = np.array([3.0, 6.0, 9.5])


@dataclass
class ShadowScene:
    """Items and a camera for the shadow effect, the surfaces as one mesh for rays, and how to free them."""

    name: str
    items: list[DrawItem]
    view: SceneView
    rays: trimesh.Trimesh
    ray_eps: float
    fov: float = 50.0
    near_far: tuple[float, float] = (0.5, 50.0)
    mover: tuple[tuple[float, float, float], float] = ((0.0, 1.0, 0.0), 0.5)  # a moving caster's centre, radius
    releases: list[Callable[[], None]] = field(default_factory=list)

    def at_size(self, size: tuple[int, int]) -> SceneView:
        """The scene's view for a ``size`` viewport (the aspect ratio follows)."""
        return dataclasses.replace(self.view, size=size, proj=math3d.perspective(
            self.fov, size[0] / size[1], self.near_far[0], self.near_far[1]))

    def release(self) -> None:
        """Free the GL objects made for the scene."""
        for release in reversed(self.releases):
            release()
        self.releases.clear()


def _ground(half: float) -> trimesh.Trimesh:
    corners = np.array([[-half, 0, -half], [half, 0, -half], [half, 0, half], [-half, 0, half]], float)
    return trimesh.Trimesh(corners, [[0, 2, 1], [0, 3, 2]], process=False)


def synthetic_scene(ctx: RenderContext, size: tuple[int, int]) -> ShadowScene:
    """Ground, floating box and sphere, and a pillar on the ground, under a side spotlight."""
    box = trimesh.creation.box((1.2, 1.2, 1.2))
    box.unmerge_vertices()  # flat faces: corner-shared vertices would give averaged (rounded) normals
    box.apply_translation((-1.3, 1.5, 0.2))
    sphere = trimesh.creation.icosphere(3, radius=0.8)
    sphere.apply_translation((1.3, 1.6, 0.4))
    pillar = trimesh.creation.box((0.5, 2.0, 0.5))
    pillar.unmerge_vertices()
    pillar.apply_translation((-0.2, 1.0, 2.6))
    shapes = [_ground(5.0), box, sphere, pillar]
    meshes = [ctx.mesh({"in_position": s.vertices, "in_normal": s.vertex_normals}, s.faces, label="bench:truth")
              for s in shapes]
    items = [DrawItem(mesh, np.eye(4), Material(), name=f"shape{k}") for k, mesh in enumerate(meshes)]
    view = SceneView(math3d.look_at(SYNTHETIC_EYE, (0.0, 0.5, 0.0)),
                     math3d.perspective(50.0, size[0] / size[1], 0.5, 50.0), SYNTHETIC_EYE, size, 0.0,
                     SYNTHETIC_LIGHT)
    scene = ShadowScene("synthetic", items, view, trimesh.util.concatenate(shapes), 1e-3,
                        mover=((0.0, 0.6, -1.8), 0.3))
    scene.releases += [mesh.release for mesh in meshes]
    return scene


def stage_scene(ctx: RenderContext, descriptor: StageDescriptor, size: tuple[int, int], t: float = 0.0) -> ShadowScene:
    """A shadow scene from a stage: its items, its camera at song time ``t``, its placed meshes for rays."""
    from game.render.stage_renderer import StageRenderer

    renderer = StageRenderer(ctx, descriptor, "shadow")
    try:
        view = renderer.scene_view(t, size)
        parts = []
        for ref in descriptor.models:
            placement = ref.matrix()
            for part in load_model(ref.path).meshes:
                mesh = trimesh.Trimesh(part.positions, np.asarray(part.indices).reshape(-1, 3), process=False)
                mesh.apply_transform(placement @ part.transform)
                parts.append(mesh)
    except BaseException:
        renderer.release()
        raise
    extent = float(np.ptp(np.concatenate([p.bounds for p in parts]), axis=0).max())
    camera = descriptor.camera
    scene = ShadowScene(descriptor.name, list(renderer.items), view, trimesh.util.concatenate(parts),
                        max(1e-3, 2e-6 * extent), fov=camera.fov, near_far=(camera.near, camera.far))
    scene.releases.append(renderer.release)
    return scene


def offscreen_target(ctx: RenderContext, size: tuple[int, int], label: str = "bench") -> Framebuffer:
    """An RGBA8 colour texture with a depth renderbuffer; ``release_target`` frees all three."""
    color = ctx.texture2d(size, 4, label=f"{label}:color")
    return ctx.framebuffer([color], ctx.renderbuffer(size, "depth24", label=f"{label}:depth"), label=label)


def release_target(target: Framebuffer) -> None:
    """Release a target made by ``offscreen_target`` and its attachments."""
    attachments = [*target.color, target.depth]
    target.release()
    for obj in attachments:
        if obj is not None:
            obj.release()
