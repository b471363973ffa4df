"""The spotlight's shadow-map pass: casters' depth rendered straight into a depth texture, static ones cached.

The pass owns its depth textures and framebuffers (no copy from the back buffer). Static casters are
rendered once into the *static* map and reused while the light and the static geometry stay put. Moving
casters (``DrawItem.static`` False, e.g. the dancer) are added per frame in one of three ways:

- ``"blit"``: copy the cached static depth into a per-frame map (``glBlitFramebuffer``, depth bit) and
  draw only the moving casters on top;
- ``"copy"``: the same with ``glCopyImageSubData`` (texture to texture, OpenGL 4.3 or ARB_copy_image);
- ``"redraw"``: draw every caster into one map each frame (no cache while something moves).

Blit and copy restore only the texels the moving casters covered last frame or cover now (the light-space
rectangle of their bounds, ``caster_rect``); the rest of the per-frame map already equals the static one.
A dancer a few metres tall under a light that spans a stadium touches a few hundred of 4M texels.

Which is cheaper depends on the static triangle count against the map size; see ``DEFAULT_DYNAMIC_UPDATE``
and the benchmark (game/bench/dynamic.py), which measures all three.
The light's matrices and the Poisson disk are plain numpy functions, testable without a GL context.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from OpenGL import GL

from game.render.glbase import GLObject, first_name
from game.render.math3d import look_at, perspective, scale, translate
from game.stages.effect_params import DEFAULT_DYNAMIC_UPDATE, DYNAMIC_UPDATES, MAP_SIZES

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.effects.base import DrawItem, SpotLight
    from game.render.textures import Framebuffer, Texture

# Measured with game.bench.dynamic on llvmpipe (2 shared cores, medians; ~60k static vertices in 94 items, a
# 5k-triangle moving caster with its bounds), map 512/2048/4096: blit 1.0/1.7/2.7 ms, copy 0.9/2.0/2.5 ms,
# redraw 27/28/42 ms (restoring the whole map instead of the caster's rectangle: blit 1.7/5.0/14.5 ms). Blit
# and copy are equal within the noise and 15-30x cheaper than redraw; blit needs only OpenGL 3.3.
MAX_FOV_DEG = 170.0  # a wider frustum wastes nearly all texels; the cone beyond it counts as lit
UP = np.array([0.0, 1.0, 0.0])
# clip space [-1, 1]^3 -> texture space [0, 1]^3 (xy = uv, z = window depth with glDepthRange(0, 1))
TEXTURE_FROM_CLIP = translate(0.5, 0.5, 0.5) @ scale(0.5)
# per corner of an AABB (min, max rows), which row each axis takes: the 8 corners
BOX_CORNERS = np.stack(np.meshgrid([0, 1], [0, 1], [0, 1], indexing="ij"), -1).reshape(-1, 3)


def light_fov_deg(light: SpotLight) -> float:
    """The shadow frustum's full angle: the outer cone (the map's square holds the cone's circle)."""
    return float(min(2.0 * light.outer_deg, MAX_FOV_DEG))


def light_view(light: SpotLight) -> np.ndarray:
    """The light's view matrix; stays finite for a light straight overhead (look_at picks another up)."""
    return look_at(light.position, np.asarray(light.position, float) + light.direction, UP)


def light_projection(light: SpotLight) -> np.ndarray:
    """The light's perspective projection (square, the outer cone angle, the light's near/far)."""
    return perspective(light_fov_deg(light), 1.0, light.near, light.far)


def light_view_projection(light: SpotLight) -> np.ndarray:
    """World -> the light's clip space."""
    return light_projection(light) @ light_view(light)


def texel_world_scale(light: SpotLight, size: int) -> float:
    """World size of one map texel per unit of distance along the light's axis."""
    return 2.0 * math.tan(math.radians(light_fov_deg(light)) / 2.0) / size


def light_key(light: SpotLight) -> tuple[float, ...]:
    """What of the light the shadow map depends on (a change invalidates the static cache)."""
    return (*np.asarray(light.position, float).tolist(), *light.direction.tolist(), light_fov_deg(light),
            float(light.near), float(light.far))


def poisson_disk(count: int, seed: int = 7, candidates: int = 24) -> np.ndarray:
    """``count`` well-spread points in the unit disk (best-candidate sampling), deterministic per seed.

    Each new point is the farthest of ``candidates`` random ones from the points chosen so far, which
    approximates a Poisson-disk distribution without rejection loops.
    """
    if count < 1:
        raise ValueError(f"poisson disk needs at least one point, got {count}")
    rng = np.random.default_rng(seed)
    points = np.zeros((count, 2))
    for i in range(count):
        radius = np.sqrt(rng.random(candidates))  # uniform over the disk's area
        angle = rng.random(candidates) * 2.0 * math.pi
        trial = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
        if i == 0:
            points[0] = trial[0]
            continue
        nearest = np.min(np.linalg.norm(trial[:, None, :] - points[None, :i, :], axis=2), axis=1)
        points[i] = trial[int(np.argmax(nearest))]
    return points


def copy_image_available(ctx: RenderContext) -> bool:
    """Whether the driver has glCopyImageSubData (core in OpenGL 4.3)."""
    return ctx.version >= (4, 3) and bool(GL.glCopyImageSubData)


def caster_rect(items: Sequence[DrawItem], light_vp: np.ndarray, size: int) -> tuple[int, int, int, int]:
    """The texel rectangle (x0, y0, x1, y1), end-exclusive, that covers ``items`` drawn into a ``size`` map.

    Conservative: the projected corners of each item's world bounds plus one texel (rasterisation and the
    linear filter reach a texel beyond). The whole map when an item has no bounds or reaches behind the light.
    """
    whole = (0, 0, size, size)
    if any(item.bounds is None for item in items):
        return whole
    boxes = np.stack([np.asarray(item.bounds, np.float64) for item in items])  # (K, 2, 3)
    points = boxes[:, BOX_CORNERS, [0, 1, 2]].reshape(-1, 3)  # (8K, 3)
    clip = np.c_[points, np.ones(len(points))] @ np.asarray(light_vp, np.float64).T
    if (clip[:, 3] <= 1e-9).any():
        return whole
    texels = (clip[:, :2] / clip[:, 3:] * 0.5 + 0.5) * size
    low = np.clip(np.floor(texels.min(axis=0)) - 1, 0, size).astype(int)
    high = np.clip(np.ceil(texels.max(axis=0)) + 1, 0, size).astype(int)
    return int(low[0]), int(low[1]), int(high[0]), int(high[1])


def rect_union(a: tuple[int, int, int, int] | None, b: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
    """The smallest rectangle holding both (``a`` None: just ``b``)."""
    if a is None:
        return b
    return min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3])


def static_signature(items: Sequence[DrawItem]) -> tuple[Hashable, ...]:
    """Identity and placement of the static casters: a change means the cached map is stale."""
    return tuple((id(item.mesh), np.asarray(item.model, np.float64).tobytes()) for item in items)


class DepthSampler(GLObject):
    """A sampler object that reads a depth texture as plain values (no compare, nearest, border depth 1).

    Bound to a second unit, it lets one shader read raw depth (``none`` filter, PCSS blocker search) from
    the same texture that a ``sampler2DShadow`` compares through the texture's own parameters.
    """

    kind = "sampler"

    def __init__(self, ctx: RenderContext, label: str = "") -> None:
        super().__init__(ctx, first_name(ctx.gl.glGenSamplers(1)), label)
        gl = ctx.gl
        gl.glSamplerParameteri(self.glo, GL.GL_TEXTURE_COMPARE_MODE, GL.GL_NONE)
        for pname in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
            gl.glSamplerParameteri(self.glo, pname, GL.GL_NEAREST)
        for pname in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T):
            gl.glSamplerParameteri(self.glo, pname, GL.GL_CLAMP_TO_BORDER)
        gl.glSamplerParameterfv(self.glo, GL.GL_TEXTURE_BORDER_COLOR, np.ones(4, np.float32))

    def bind(self, unit: int) -> None:
        """Override the sampling state of texture unit ``unit``."""
        self.ctx.gl.glBindSampler(unit, self.glo)

    def unbind(self, unit: int) -> None:
        """Give unit ``unit`` back to its texture's own parameters."""
        self.ctx.gl.glBindSampler(unit, 0)

    def _delete(self) -> None:
        self.ctx.gl.glDeleteSamplers(1, [self.glo])


class ShadowMapPass:
    """Renders casters' depth from the light; ``texture`` is the map the lit pass samples this frame."""

    def __init__(self, ctx: RenderContext, size: int, bias_slope: float, bias_constant: float,
                 dynamic_update: str = DEFAULT_DYNAMIC_UPDATE) -> None:
        if size not in MAP_SIZES:
            raise ValueError(f"shadow map size must be one of {MAP_SIZES}, got {size!r}")
        if dynamic_update not in DYNAMIC_UPDATES:
            raise ValueError(f"shadow dynamic_update must be one of {DYNAMIC_UPDATES}, "
                             f"got {dynamic_update!r}")
        self.ctx = ctx
        self.size = size
        self.bias_slope = float(bias_slope)  # glPolygonOffset factor: times the depth slope per texel
        self.bias_constant = float(bias_constant)  # glPolygonOffset units: smallest depth steps
        if dynamic_update == "copy" and not copy_image_available(ctx):
            raise ValueError("shadow dynamic_update 'copy' needs OpenGL 4.3 (glCopyImageSubData); use 'blit'")
        self.dynamic_update = dynamic_update
        self.program = ctx.load_program("shadow_depth")
        self.static_map, self.static_target = self._map("static")
        self._frame_map: Texture | None = None
        self._frame_target: Framebuffer | None = None
        self.texture: Texture = self.static_map
        self.static_renders = 0  # times the static casters' map was rendered
        self.dynamic_updates = 0  # frames that added moving casters
        self.restored_texels = 0  # texels copied from the static map by the last dynamic update
        self._static_key: tuple | None = None
        self._dirty: tuple[int, int, int, int] | None = None  # frame-map texels that differ from the static map

    def _map(self, role: str) -> tuple[Texture, Framebuffer]:
        texture = self.ctx.depth_texture((self.size, self.size), compare=True, filter="linear", wrap="border",
                                         label=f"shadow:{role}")
        return texture, self.ctx.framebuffer(depth=texture, label=f"shadow:{role}")

    def invalidate(self) -> None:
        """Forget the cached static map (the static geometry changed in a way its signature misses)."""
        self._static_key = None

    def update(self, static: Sequence[DrawItem], moving: Sequence[DrawItem], light_vp: np.ndarray,
               light: Hashable) -> list[str]:
        """Bring the map up to date for this frame; returns the passes run ("shadow_map", "shadow_dynamic").

        Leaves the shadow framebuffer bound: the caller restores its own target.
        """
        if moving and self.dynamic_update == "redraw":
            self._draw(self.static_target, [*static, *moving], light_vp, clear=True)
            self._static_key = None  # the map now holds moving casters too
            self.texture = self.static_map
            self.dynamic_updates += 1
            return ["shadow_dynamic"]
        ran = []
        # in a fixed order: callers sort items by distance, which changes as the camera moves, and the signature
        # follows the order (a stage's DrawItems live as long as the stage)
        static = sorted(static, key=id)
        key = (light, static_signature(static))
        if key != self._static_key:
            self._draw(self.static_target, static, light_vp, clear=True)
            self._static_key = key
            self._dirty = None  # the frame map is stale everywhere, even if no mover comes this frame
            self.static_renders += 1
            ran.append("shadow_map")
        if not moving:
            self.texture = self.static_map
            return ran
        if self._frame_target is None:
            self._frame_map, self._frame_target = self._map("frame")
        whole = (0, 0, self.size, self.size)
        now = caster_rect(moving, light_vp, self.size)
        # after a static re-render or on the first use the frame map is stale everywhere
        stale = whole if ran or self._dirty is None else rect_union(self._dirty, now)
        self._copy_static_depth(stale)
        self._draw(self._frame_target, moving, light_vp, clear=False)
        self._dirty = now
        self.texture = self._frame_map
        self.dynamic_updates += 1
        ran.append("shadow_dynamic")
        return ran

    def _copy_static_depth(self, rect: tuple[int, int, int, int]) -> None:
        gl = self.ctx.gl
        x0, y0, x1, y1 = rect
        self.restored_texels = max(x1 - x0, 0) * max(y1 - y0, 0)
        if not self.restored_texels:
            return
        if self.dynamic_update == "copy":
            gl.glCopyImageSubData(self.static_map.glo, GL.GL_TEXTURE_2D, 0, x0, y0, 0,
                                  self._frame_map.glo, GL.GL_TEXTURE_2D, 0, x0, y0, 0, x1 - x0, y1 - y0, 1)
            return
        gl.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.static_target.glo)
        gl.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self._frame_target.glo)
        gl.glBlitFramebuffer(x0, y0, x1, y1, x0, y0, x1, y1, GL.GL_DEPTH_BUFFER_BIT, GL.GL_NEAREST)
        self.ctx.invalidate_framebuffer_binding()

    def _draw(self, target: Framebuffer, items: Sequence[DrawItem], light_vp: np.ndarray,
              clear: bool) -> None:
        ctx, gl, program = self.ctx, self.ctx.gl, self.program
        target.use()
        ctx.depth_mask(True)
        if clear:
            gl.glClearDepth(1.0)
            gl.glClear(GL.GL_DEPTH_BUFFER_BIT)
        ctx.enable(GL.GL_DEPTH_TEST, GL.GL_POLYGON_OFFSET_FILL)
        ctx.disable(GL.GL_CULL_FACE, GL.GL_BLEND)  # both faces cast: open meshes (a plane) shadow too
        gl.glPolygonOffset(self.bias_slope, self.bias_constant)
        for item in items:
            program["u_light_mvp"] = light_vp @ item.model
            item.mesh.render(program)
        ctx.disable(GL.GL_POLYGON_OFFSET_FILL)

    def release(self) -> None:
        """Release the program, the maps and their framebuffers."""
        for obj in (self._frame_target, self._frame_map, self.static_target, self.static_map, self.program):
            if obj is not None:
                obj.release()
        self._frame_map = self._frame_target = None
