"""The effect plug-in interface of the stage renderer.

An effect turns the stage's draw items into pixels with its own passes (a depth
pass for shadows, an outline pass for toon). It declares which passes it may run;
the stage renderer builds only what the chosen effect needs. Effects get everything
through arguments: no module-level GL state.

Shader conventions shared by every effect (see shaders/common/lighting.glsl):
vertex inputs ``in_position`` (vec3), ``in_normal`` (vec3), ``in_uv`` (vec2);
matrices ``u_model``, ``u_view``, ``u_proj`` (mat4) and ``u_normal_matrix`` (mat3,
eye space); material ``u_base_color`` (vec4), ``u_specular`` (vec3), ``u_shininess``,
``u_use_texture`` (int) with ``u_texture`` on unit 0; light uniforms as in
lighting.glsl, in eye space.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from OpenGL import GL

from game.render.math3d import normal_matrix, normalize

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.program import Program
    from game.render.resources import Mesh
    from game.render.textures import Texture


@dataclass(frozen=True)
class SpotLight:
    """A spotlight in world space; cone half-angles in degrees."""

    position: np.ndarray
    target: np.ndarray
    color: np.ndarray = field(default_factory=lambda: np.ones(3))
    inner_deg: float = 25.0
    outer_deg: float = 35.0
    ambient: np.ndarray = field(default_factory=lambda: np.full(3, 0.15))
    near: float = 0.5
    far: float = 100.0

    @property
    def direction(self) -> np.ndarray:
        d = np.asarray(self.target, float) - np.asarray(self.position, float)
        n = float(np.linalg.norm(d))
        return d / n if n > 1e-12 else np.array([0.0, -1.0, 0.0])


def light_uniforms(light: SpotLight, view: np.ndarray) -> dict[str, object]:
    """The uniforms of shaders/common/lighting.glsl for ``light``, in the eye space of ``view``."""
    position = view @ np.append(np.asarray(light.position, np.float64), 1.0)
    direction = view[:3, :3] @ light.direction
    return {
        "u_light_pos_eye": position[:3],
        "u_light_dir_eye": normalize(direction),
        "u_light_color": np.asarray(light.color, np.float64),
        "u_light_cos_inner": math.cos(math.radians(light.inner_deg)),
        "u_light_cos_outer": math.cos(math.radians(light.outer_deg)),
        "u_ambient": np.asarray(light.ambient, np.float64),
    }


@dataclass
class Material:
    """Surface parameters of a draw item (colours linear 0..1)."""

    base_color: np.ndarray = field(default_factory=lambda: np.array([0.8, 0.8, 0.8, 1.0]))
    specular: np.ndarray = field(default_factory=lambda: np.full(3, 0.3))
    shininess: float = 32.0
    texture: Texture | None = None


@dataclass
class DrawItem:
    """One mesh with its world transform and material. ``static`` items never move."""

    mesh: Mesh
    model: np.ndarray  # 4x4 float64, world from object
    material: Material
    static: bool = True
    casts_shadow: bool = True
    outline: bool = True
    name: str = ""
    bounds: np.ndarray | None = None  # (2, 3) world-space AABB, for culling
    cull_back: bool = False  # closed and outward-wound in world space: back faces need not be drawn


@dataclass(frozen=True)
class SceneView:
    """What one frame looks through: camera matrices (float64), viewport size, song time."""

    view: np.ndarray
    proj: np.ndarray
    camera_position: np.ndarray
    size: tuple[int, int]
    time: float
    light: SpotLight
    cull_back_faces: bool = True  # False: every face is rasterised (the benchmark's no-culling baseline)


def culls_back(closed: bool, model: np.ndarray) -> bool:
    """Whether an item may be drawn with back faces culled: a closed mesh not mirrored by ``model`` (a mirror
    turns it inside out)."""
    return bool(closed) and float(np.linalg.det(np.asarray(model, np.float64)[:3, :3])) > 0.0


def eye_normal_matrices(items: Sequence[DrawItem], view: SceneView) -> list[np.ndarray]:
    """Each item's eye-space normal matrix; items placed alike (many stages bake placement in) share one."""
    by_model: dict[bytes, np.ndarray] = {}
    out = []
    for item in items:
        key = item.model.dtype.str.encode() + item.model.tobytes()
        if key not in by_model:
            by_model[key] = normal_matrix(view.view @ item.model)
        out.append(by_model[key])
    return out


def cull_faces_of(ctx: RenderContext, item: DrawItem, view: SceneView) -> None:
    """Back-face culling on for a closed item (when the view culls), off for open ones, before drawing it."""
    if item.cull_back and view.cull_back_faces:
        ctx.enable(GL.GL_CULL_FACE)
    else:
        ctx.disable(GL.GL_CULL_FACE)


def draw_lit_items(program: Program, items: Sequence[DrawItem], view: SceneView,
                   normal_matrices: Sequence[np.ndarray] | None = None, fallback: Texture | None = None) -> None:
    """Set each item's matrices and material (the conventions above) and draw it with ``program``, back faces
    culled for closed items; culling is off afterwards.

    ``normal_matrices``: per item, when the caller has them already (else computed from ``view``);
    ``fallback``: bound on unit 0 for untextured items (else unit 0 is left as it is).
    """
    if normal_matrices is None:
        normal_matrices = eye_normal_matrices(items, view)
    for item, normals in zip(items, normal_matrices, strict=True):
        material = item.material
        program.update({
            "u_model": item.model,
            "u_normal_matrix": normals,
            "u_base_color": np.asarray(material.base_color, np.float64),
            "u_specular": np.asarray(material.specular, np.float64),
            "u_shininess": float(material.shininess),
            "u_use_texture": int(material.texture is not None),
        })
        if (material.texture or fallback) is not None:
            (material.texture or fallback).use(0)
        cull_faces_of(program.ctx, item, view)
        item.mesh.render(program)
    program.ctx.disable(GL.GL_CULL_FACE)


class Effect(ABC):
    """A named look (phong, toon, shadow). Subclasses set ``name`` and ``passes``."""

    name: ClassVar[str]
    passes: ClassVar[tuple[str, ...]]  # every pass this effect may run, e.g. ("shadow_map", "lit")

    def __init__(self, ctx: RenderContext, params: Mapping[str, Any]) -> None:
        self.ctx = ctx
        self.params = dict(params)

    @abstractmethod
    def render(self, items: Sequence[DrawItem], view: SceneView) -> list[str]:
        """Draw ``items`` into the bound framebuffer; return the passes run this frame, in order."""

    def invalidate_static(self) -> None:  # noqa: B027 - optional hook
        """The static geometry or the light changed: drop whatever was cached from them."""

    @abstractmethod
    def release(self) -> None:
        """Release every GL object this effect created."""
