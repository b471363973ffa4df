"""The stage renderer: a stage descriptor turned into GL draw items, a sky and an effect, drawn per frame.

``StageRenderer(ctx, descriptor)`` loads the stage's models, uploads each mesh and texture once (nodes
that share a mesh share its buffers), builds the effect named by the stage (or an override) through the
effect registry, and the sky. ``render(t, size, extra_items)`` draws into the bound framebuffer: clear,
sky (if any), then the effect with the stage's items plus per-frame ones (the dancer), after frustum
culling, nearest first; closed meshes (``MeshData.closed``) are drawn with back faces culled. The passes
run are returned and kept in ``last_passes``. ``release()`` frees every GL object.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from OpenGL import GL

from game.render.effects import create_effect
from game.render.effects.base import DrawItem, Material, SceneView, SpotLight, culls_back
from game.render.math3d import look_at, perspective
from game.render.sky import Sky
from game.stages.model import MeshData, ModelError, load_model

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.effects.base import Effect
    from game.render.resources import Mesh
    from game.render.textures import Texture
    from game.stages.stage import ModelRef, StageDescriptor

CLEAR_COLOR = (0.0, 0.0, 0.0, 1.0)  # what shows where a stage without sky has no geometry
LIGHT_CULL_MARGIN_DEG = 10.0  # widen the light's cone when keeping shadow casters: culling must not clip


def spot_light(descriptor: StageDescriptor) -> SpotLight:
    """The stage's light as the effects' SpotLight."""
    light = descriptor.light
    return SpotLight(position=np.array(light.position), target=np.array(light.target),
                     color=np.array(light.color), inner_deg=light.inner_deg, outer_deg=light.outer_deg,
                     ambient=np.array(light.ambient), near=light.near, far=light.far)


def frustum_planes(view_proj: np.ndarray) -> np.ndarray:
    """The 6 planes (a, b, c, d) of a clip-space frustum, inside where a x + b y + c z + d >= 0."""
    m = np.asarray(view_proj, np.float64)
    planes = np.array([m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[3] + m[2], m[3] - m[2]])
    return planes / np.maximum(np.linalg.norm(planes[:, :3], axis=1), 1e-300)[:, None]


def boxes_outside(planes: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """For (K, 2, 3) AABBs: True where a box lies entirely behind one of the planes (conservative)."""
    boxes = np.asarray(boxes, np.float64).reshape(-1, 2, 3)
    normals, offsets = planes[:, :3], planes[:, 3]
    # the box corner furthest along each plane's normal: max where the normal is positive, else min
    farthest = np.where(normals[None] > 0, boxes[:, 1][:, None], boxes[:, 0][:, None])  # (K, 6, 3)
    return ((farthest * normals[None]).sum(axis=2) + offsets[None] < 0).any(axis=1)


def front_to_back(items: Sequence[DrawItem], eye: np.ndarray) -> list[DrawItem]:
    """``items`` ordered by the distance from ``eye`` to the far side of their bounds (stable; unbounded first).

    Opaque items drawn near to far let the depth test reject hidden fragments before shading them: a ground
    that encloses the whole stage goes last. On llvmpipe this took Stonehenge's lit pass from ~340 to ~220 ms
    at 1280x720.
    """
    bounded = [i for i, item in enumerate(items) if item.bounds is not None]
    far_side = np.zeros(len(items))
    if bounded:
        boxes = np.stack([items[i].bounds for i in bounded]).astype(np.float64)  # (K, 2, 3)
        far_side[bounded] = (np.linalg.norm(boxes.mean(axis=1) - np.asarray(eye, np.float64), axis=1)
                             + np.linalg.norm(boxes[:, 1] - boxes[:, 0], axis=1) / 2.0)
    return [items[i] for i in np.argsort(far_side, kind="stable")]


def light_view_projection(light: SpotLight) -> np.ndarray:
    """A perspective covering the spotlight's cone (with a margin), for keeping its shadow casters."""
    fov = min(2.0 * light.outer_deg + LIGHT_CULL_MARGIN_DEG, 170.0)
    return perspective(fov, 1.0, light.near, light.far) @ look_at(light.position, light.target)


def lens_shifted(proj: np.ndarray, shift_x: float, zoom: float = 1.0) -> np.ndarray:
    """``proj`` with the picture scaled by ``zoom`` about the frame's centre, then moved sideways by ``shift_x``
    in normalised device x (a lens shift: the perspective is the same)."""
    out = np.array(proj, np.float64)
    out[:2] *= zoom
    out[0] += shift_x * out[3]
    return out


def stage_view(descriptor: StageDescriptor, light: SpotLight, t: float, size: tuple[int, int],
               cull_back_faces: bool = True, players: int = 1) -> SceneView:
    """The stage camera's view at song time ``t`` for a ``size`` viewport, lit by ``light``, framed for
    ``players`` players (``CameraDesc.lens``: where the camera's target appears across the frame)."""
    camera = descriptor.camera
    position, target = camera.pose(t)
    width, height = int(size[0]), int(size[1])
    aspect = width / max(height, 1)
    proj = lens_shifted(perspective(camera.fov, aspect, camera.near, camera.far), *camera.lens(players, aspect))
    return SceneView(view=look_at(position, target), proj=proj, camera_position=position, size=(width, height),
                     time=float(t), light=light, cull_back_faces=cull_back_faces)


class StageRenderer:
    """Owns a stage's meshes, textures, sky and effect; draws one frame of it per ``render`` call."""

    def __init__(self, ctx: RenderContext, descriptor: StageDescriptor, effect_override: str | None = None,
                 effect_params_override: Mapping[str, Any] | None = None, frustum_culling: bool = True,
                 back_face_culling: bool = True) -> None:
        self.ctx = ctx
        # off: every item, or every face, is drawn (the benchmark's baselines)
        self.frustum_culling = frustum_culling
        self.back_face_culling = back_face_culling
        self.descriptor = descriptor
        self.light = spot_light(descriptor)
        self.items: list[DrawItem] = []
        self.meshes: list[Mesh] = []
        self.textures: list[Texture] = []
        self.effect: Effect | None = None
        self.sky: Sky | None = None
        self.last_passes: list[str] = []
        self.last_culled: list[str] = []  # names of the items the last frame's culling dropped
        self.effect_name = effect_override or descriptor.effect
        # the stage's params belong to its own effect; another effect gets only the overrides
        params = dict(descriptor.effect_params) if self.effect_name == descriptor.effect else {}
        params.update(effect_params_override or {})
        try:
            self._load_models()
            self.effect = create_effect(ctx, self.effect_name, params)
            if descriptor.sky.kind != "none":
                self.sky = Sky(ctx, descriptor.sky)
        except BaseException:
            self.release()
            raise
        keeps_casters = any("shadow" in name for name in self.effect.passes)
        # the light never moves for a stage: the cone that keeps moving casters is computed once
        self._light_planes = frustum_planes(light_view_projection(self.light)) if keeps_casters else None

    # ---- loading ---------------------------------------------------------------------------------------

    def _load_models(self) -> None:
        models = {}  # path -> ModelData: a model placed twice is read once
        uploaded: dict[int, tuple[Mesh, Texture | None]] = {}  # id(positions) -> GL objects
        for ref in self.descriptor.models:
            if ref.path not in models:
                models[ref.path] = load_model(ref.path)
            for part in models[ref.path].meshes:
                key = id(part.positions)  # parts of one trimesh geometry share their arrays
                if key not in uploaded:
                    uploaded[key] = self._upload(part, f"{ref.path.stem}/{part.name}", ref.path)
                self.items.append(self._item(ref, part, *uploaded[key]))

    def _upload(self, part: MeshData, label: str, path: Path) -> tuple[Mesh, Texture | None]:
        attributes = {"in_position": part.positions, "in_normal": part.normals}
        if part.uvs is not None:
            attributes["in_uv"] = part.uvs
        mesh = self.ctx.mesh(attributes, part.indices, label=label)
        self.meshes.append(mesh)
        texture = None
        if part.texture is not None:
            height, width = part.texture.shape[:2]
            limit = self.ctx.max_texture_size  # the loader checked the common limit; this driver's may be lower
            if max(width, height) > limit:
                raise ModelError(f"{path}: mesh {part.name!r} has a texture of {width}x{height} pixels, larger "
                                 f"than this GL's limit of {limit} pixels a side")
            # GL's row 0 is v = 0, the image's bottom row (uvs follow OpenGL): upload bottom row first
            texture = self.ctx.texture2d((width, height), 4, data=np.ascontiguousarray(part.texture[::-1]),
                                         filter="mipmap", wrap="repeat", label=f"{label}:texture")
            self.textures.append(texture)
        return mesh, texture

    @staticmethod
    def _item(ref: ModelRef, part: MeshData, mesh: Mesh, texture: Texture | None) -> DrawItem:
        placement = ref.matrix()
        material = Material(base_color=np.array(part.base_color, np.float64), texture=texture)
        model = placement @ part.transform
        return DrawItem(mesh=mesh, model=model, material=material,
                        static=ref.static, casts_shadow=ref.casts_shadow, outline=ref.outline,
                        name=f"{ref.path.stem}/{part.name}", bounds=part.bounds(placement),
                        cull_back=culls_back(part.closed, model))

    # ---- per frame -------------------------------------------------------------------------------------

    def scene_view(self, t: float, size: tuple[int, int], players: int = 1) -> SceneView:
        """Camera matrices at song time ``t`` (a pure function of ``t``) for a ``size`` viewport, framed for
        ``players`` players."""
        return stage_view(self.descriptor, self.light, t, size, self.back_face_culling, players)

    def visible_items(self, items: Sequence[DrawItem], view: SceneView) -> list[DrawItem]:
        """``items`` minus those whose world AABB lies outside the camera's frustum (order kept).

        With a shadow-mapping effect, static casters are always kept (they fill its cached map, and a
        changing set would invalidate it) and moving casters are kept while inside the light's cone.
        Items without ``bounds`` are never culled; with ``frustum_culling`` off every item is kept.
        """
        if not self.frustum_culling:
            self.last_culled = []
            return list(items)
        boxed = [i for i, item in enumerate(items) if item.bounds is not None]
        outside = np.zeros(len(items), bool)
        if boxed:
            boxes = np.stack([items[i].bounds for i in boxed])
            hidden = boxes_outside(frustum_planes(view.proj @ view.view), boxes)
            if self._light_planes is not None:
                in_light = ~boxes_outside(self._light_planes, boxes)
                for k, i in enumerate(boxed):
                    item = items[i]
                    if item.casts_shadow and (item.static or in_light[k]):
                        hidden[k] = False
            outside[boxed] = hidden
        self.last_culled = [item.name for item, out in zip(items, outside, strict=True) if out]
        return [item for item, out in zip(items, outside, strict=True) if not out]

    def render(self, t: float, size: tuple[int, int], extra_items: Sequence[DrawItem] = (),
               players: int = 1) -> list[str]:
        """Draw the frame at song time ``t`` into the bound framebuffer; returns (and keeps) the passes run.

        The caller binds the target and its viewport; ``size`` gives the aspect ratio; ``players`` (1 or 2)
        frames the picture so the dancer stands clear of that many arrow lanes (``CameraDesc.screen_x``).
        Afterwards depth test and culling are off and blending on, ready for the 2D track and HUD.
        """
        if self.effect is None:
            raise RuntimeError(f"stage {self.descriptor.name!r}: render after release")
        ctx = self.ctx
        view = self.scene_view(t, size, players)
        ctx.depth_mask(True)
        ctx.gl.glClearColor(*CLEAR_COLOR)
        ctx.gl.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        passes = []
        if self.sky is not None:
            self.sky.render(view)
            passes.append("sky")
        visible = self.visible_items([*self.items, *extra_items], view)
        passes += self.effect.render(front_to_back(visible, view.camera_position), view)
        ctx.disable(GL.GL_DEPTH_TEST, GL.GL_CULL_FACE)
        ctx.enable(GL.GL_BLEND)
        ctx.depth_mask(True)
        self.last_passes = passes
        return passes

    def release(self) -> None:
        """Release the effect, the sky, every mesh and texture (idempotent)."""
        for owner in (self.effect, self.sky):
            if owner is not None:
                owner.release()
        self.effect = self.sky = None
        for mesh in self.meshes:
            mesh.release()
        for texture in self.textures:
            texture.release()
        self.meshes.clear()
        self.textures.clear()
        self.items.clear()
