"""The toon (cel) effect: Phong light quantised through 1D ramps, inverted-hull ink outlines, optional edges.

Passes, in order:
  ``toon``     every item, lit by shaders/toon.* (ramp coordinates are documented in toon.frag:
               diffuse ``max(N.L, 0) * spot``, specular ``max(R.V, 0)^shininess * spot``).
  ``outline``  items with ``outline=True``: the mesh again with front faces culled, pushed out along the
               normal by ``outline_width_px`` pixels in clip space (shaders/outline.*). A mesh with hard
               edges (split normals) is drawn as a hull copy with averaged normals, made once, so the
               ink has no gaps. Skipped when the width is 0 or no item wants an outline.
  ``edges``    (param ``edges = true``) creases and depth discontinuities found in a normal+depth
               buffer (an RGBA16F colour target, not a depth texture), inked by a full-screen pass
               (shaders/edges*.*); items without outlines occlude but take no ink.
No shadow map and no pass from the light. ``render`` leaves depth test and face culling off and
blending on (the context's 2D default), so the track and HUD can be drawn on top.

Params (stage TOML, all optional): ``diffuse_ramp`` / ``specular_ramp`` (PNG path or (W, 4) uint8
array; default the 3-band diffuse and 2-band specular presets), ``outline_width_px`` (2.0),
``outline_color`` ((r, g, b[, a]) in 0..1 or "#rrggbb", default black), ``edges`` (false),
``crease_deg`` (45: the facet angle the edge pass inks).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from OpenGL import GL

from game.render.context import RenderContext
from game.render.effects.base import DrawItem, Effect, SceneView, draw_lit_items, eye_normal_matrices, light_uniforms
from game.render.program import Program
from game.render.ramps import diffuse_ramp, load_ramp, ramp_texture, specular_ramp
from game.render.resources import Mesh
from game.render.textures import Framebuffer, Renderbuffer, Texture
from game.stages.effect_params import ToonParams

DEFAULT_OUTLINE_WIDTH_PX = ToonParams.outline_width_px
DEFAULT_CREASE_DEG = ToonParams.crease_deg
# relative second difference of 1/depth that counts as a discontinuity (see shaders/edges.frag)
EDGE_DEPTH_THRESHOLD = 0.05
_RAMP_UNIT = {"u_diffuse_ramp": 1, "u_specular_ramp": 2}  # unit 0 is the material texture


@dataclass(frozen=True)
class ToonSettings:
    """The validated effect parameters."""

    diffuse_ramp: np.ndarray
    specular_ramp: np.ndarray
    outline_width_px: float = DEFAULT_OUTLINE_WIDTH_PX
    outline_color: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    edges: bool = False
    crease_deg: float = DEFAULT_CREASE_DEG


def parse_params(params: Mapping[str, Any]) -> ToonSettings:
    """Validate the stage's effect params (``ToonParams``) and load the ramps (ramp errors name the file)."""
    p = ToonParams.parse(params)
    return ToonSettings(
        diffuse_ramp=diffuse_ramp(3) if p.diffuse_ramp is None else load_ramp(p.diffuse_ramp),
        specular_ramp=specular_ramp(2) if p.specular_ramp is None else load_ramp(p.specular_ramp),
        outline_width_px=p.outline_width_px,
        outline_color=p.outline_color,
        edges=p.edges,
        crease_deg=p.crease_deg,
    )


def hull_normals(positions: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Normals averaged over all vertices at the same position (unit length, or zero where they cancel).

    A hard edge splits vertices (one copy per face normal); pushed along those normals the faces of an
    inverted hull come apart at the edge and the ink has gaps. Averaged, the hull stays closed.
    """
    positions = np.asarray(positions, np.float32).reshape(-1, 3)
    normals = np.nan_to_num(np.asarray(normals, np.float64).reshape(-1, 3), nan=0.0, posinf=0.0, neginf=0.0)
    _, group = np.unique(positions, axis=0, return_inverse=True)
    group = group.ravel()
    sums = np.zeros((int(group.max()) + 1 if group.size else 0, 3))
    np.add.at(sums, group, normals)
    return _unit_rows(sums[group])


def _unit_rows(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=1, keepdims=True)
    return np.where(length > 1e-12, v / np.maximum(length, 1e-12), 0.0)


class EdgePass:
    """The optional crease/silhouette pass: owns its normal+depth framebuffer (made at the view's size)."""

    def __init__(self, ctx: RenderContext, settings: ToonSettings) -> None:
        self.ctx = ctx
        self.gbuffer_program = ctx.load_program("edges_gbuffer", vertex="toon")
        self.edge_program = ctx.load_program("edges")
        self.triangle = ctx.vertex_array(self.edge_program, [], label="toon:edges:triangle")
        self.edge_program.update({"u_gbuffer": 0, "u_edge_color": settings.outline_color,
                                  "u_cos_crease": math.cos(math.radians(settings.crease_deg)),
                                  "u_depth_threshold": EDGE_DEPTH_THRESHOLD})
        self.size: tuple[int, int] | None = None
        self.data: Texture | None = None
        self.depth: Renderbuffer | None = None
        self.framebuffer: Framebuffer | None = None

    def _ensure_target(self, size: tuple[int, int]) -> Framebuffer:
        if self.framebuffer is None or self.size != size:
            self._release_target()
            self.data = self.ctx.texture2d(size, 4, "f2", filter="nearest", label="toon:edges:normal_depth")
            self.depth = self.ctx.renderbuffer(size, "depth24", label="toon:edges:depth")
            self.framebuffer = self.ctx.framebuffer([self.data], self.depth, label="toon:edges")
            self.size = size
        return self.framebuffer

    def render(self, items: Sequence[DrawItem], view: SceneView, normal_matrices: Sequence[np.ndarray]) -> None:
        """Fill the normal+depth buffer, then ink its edges into the framebuffer bound before the call."""
        ctx = self.ctx
        target = ctx.draw_framebuffer
        viewport = ctx.viewport
        framebuffer = self._ensure_target((int(view.size[0]), int(view.size[1])))
        framebuffer.clear((0.0, 0.0, 0.0, 0.0))
        ctx.enable(GL.GL_DEPTH_TEST)
        ctx.disable(GL.GL_CULL_FACE)
        program = self.gbuffer_program
        program.update({"u_view": view.view, "u_proj": view.proj})
        for item, normals in zip(items, normal_matrices, strict=True):
            program.update({"u_model": item.model, "u_normal_matrix": normals,
                            "u_ink_sign": 1.0 if item.outline else -1.0})
            item.mesh.render(program)
        ctx.bind_framebuffer(target)
        ctx.set_viewport(viewport)
        ctx.disable(GL.GL_DEPTH_TEST)
        self.data.use(0)
        self.edge_program["u_origin"] = (int(viewport[0]), int(viewport[1]))
        self.triangle.render(vertices=3)

    def _release_target(self) -> None:
        for obj in (self.framebuffer, self.data, self.depth):
            if obj is not None:
                obj.release()
        self.framebuffer = self.data = self.depth = None
        self.size = None

    def release(self) -> None:
        """Release the programs, the triangle's vertex array and the framebuffer with its attachments."""
        self._release_target()
        for obj in (self.triangle, self.gbuffer_program, self.edge_program):
            obj.release()


class ToonEffect(Effect):
    """Cel shading with ink outlines. ``passes`` lists the passes this instance may run (edges if enabled)."""

    name: ClassVar[str] = "toon"
    passes: ClassVar[tuple[str, ...]] = ("toon", "outline", "edges")  # the most any instance runs

    def __init__(self, ctx: RenderContext, params: Mapping[str, Any]) -> None:
        super().__init__(ctx, params)
        self.settings = parse_params(self.params)
        # narrowed per instance, so a stage without edges never lists (or builds) the edge pass
        self.passes = ("toon", "outline", "edges") if self.settings.edges else ("toon", "outline")  # type: ignore[misc]
        self.toon_program: Program = ctx.load_program("toon")
        self.outline_program: Program = ctx.load_program("outline")
        self.diffuse_texture = ramp_texture(ctx, self.settings.diffuse_ramp, "toon:diffuse_ramp")
        self.specular_texture = ramp_texture(ctx, self.settings.specular_ramp, "toon:specular_ramp")
        self.toon_program.update({"u_texture": 0, **_RAMP_UNIT})
        self.outline_program.update({"u_outline_color": self.settings.outline_color,
                                     "u_outline_width_px": self.settings.outline_width_px})
        self.edge_pass = EdgePass(ctx, self.settings) if self.settings.edges else None
        self._hulls: dict[Mesh, Mesh | None] = {}  # per item mesh: its closed hull, None = use the mesh

    def render(self, items: Sequence[DrawItem], view: SceneView) -> list[str]:
        """Draw ``items`` into the bound framebuffer; return the passes run, in order."""
        ctx = self.ctx
        normal_matrices = eye_normal_matrices(items, view)
        ctx.enable(GL.GL_DEPTH_TEST)
        ctx.disable(GL.GL_BLEND)  # open meshes (planes) are drawn on both sides, closed ones front only
        ctx.depth_mask(True)
        self._toon_pass(items, view, normal_matrices)
        run = ["toon"]
        outlined = [(item, n) for item, n in zip(items, normal_matrices, strict=True) if item.outline]
        if outlined and self.settings.outline_width_px > 0.0:
            self._outline_pass(outlined, view)
            run.append("outline")
        if self.edge_pass is not None:
            self.edge_pass.render(items, view, normal_matrices)
            run.append("edges")
        ctx.disable(GL.GL_DEPTH_TEST, GL.GL_CULL_FACE)
        ctx.enable(GL.GL_BLEND)
        return run

    def _toon_pass(self, items: Sequence[DrawItem], view: SceneView,
                   normal_matrices: Sequence[np.ndarray]) -> None:
        program = self.toon_program
        program.update({"u_view": view.view, "u_proj": view.proj, **light_uniforms(view.light, view.view)})
        self.diffuse_texture.use(_RAMP_UNIT["u_diffuse_ramp"])
        self.specular_texture.use(_RAMP_UNIT["u_specular_ramp"])
        draw_lit_items(program, items, view, normal_matrices)

    def _outline_pass(self, outlined: Sequence[tuple[DrawItem, np.ndarray]], view: SceneView) -> None:
        ctx = self.ctx
        ctx.enable(GL.GL_CULL_FACE, GL.GL_POLYGON_OFFSET_FILL)
        ctx.gl.glCullFace(GL.GL_FRONT)
        # the hull's back faces meet the object's front faces on the silhouette at equal depth: push the
        # hull back a little so the object wins there and no ink pixel lands inside it
        ctx.gl.glPolygonOffset(1.0, 1.0)
        program = self.outline_program
        program.update({"u_view": view.view, "u_proj": view.proj,
                        "u_viewport": (float(view.size[0]), float(view.size[1]))})
        for item, normals in outlined:
            program.update({"u_model": item.model, "u_normal_matrix": normals})
            (self._hull(item.mesh) or item.mesh).render(program)
        ctx.gl.glCullFace(GL.GL_BACK)  # the default every other pass relies on
        ctx.disable(GL.GL_POLYGON_OFFSET_FILL)

    def _hull(self, mesh: Mesh) -> Mesh | None:
        """The mesh with averaged normals for the outline, when ``mesh`` has hard edges (split normals).

        Built once per mesh from its vertex buffer and kept until ``release``; None when the mesh's own
        normals already give a closed hull, and for dynamic meshes (rewritten every frame, smooth by contract).
        """
        if mesh.dynamic:
            return None
        if mesh in self._hulls:
            return self._hulls[mesh]
        hull = None
        columns = mesh.columns
        if "in_position" in columns and "in_normal" in columns and mesh.vertex_count:
            rows = np.frombuffer(mesh.vertices.read(), np.float32).reshape(mesh.vertex_count, -1)
            positions, normals = rows[:, columns["in_position"]], rows[:, columns["in_normal"]]
            averaged = hull_normals(positions, normals)
            own = _unit_rows(np.nan_to_num(normals.astype(np.float64), nan=0.0, posinf=0.0, neginf=0.0))
            if np.abs(averaged - own).max(initial=0.0) > 1e-3:
                indices = None if mesh.indices is None else np.frombuffer(mesh.indices.read(), np.uint32)
                hull = self.ctx.mesh({"in_position": positions, "in_normal": averaged}, indices, mesh.mode,
                                     label=f"{mesh.label}:hull")
        self._hulls[mesh] = hull
        return hull

    def release(self) -> None:
        """Release the programs, ramp textures, outline hulls and the edge pass (item meshes are the stage's)."""
        for hull in self._hulls.values():
            if hull is not None:
                hull.release()
        self._hulls.clear()
        if self.edge_pass is not None:
            self.edge_pass.release()
            self.edge_pass = None
        for obj in (self.toon_program, self.outline_program, self.diffuse_texture, self.specular_texture):
            obj.release()
