"""The sky dome: a full-screen gradient (with optional clouds) drawn first, behind every effect.

It needs no geometry: shaders/sky.* turn each pixel into its world-space view ray through the inverse of
projection x view-rotation and colour it by elevation. Depth test and depth writes are off, so whatever
the effect draws next covers it. The sky belongs to the stage, not to the toon or shadow effects.

Clouds are value-noise fbm on a plane above the camera. The noise is baked once into a tileable,
mipmapped texture (``cloud_noise``), so a sky pixel costs one filtered lookup instead of five octaves of
hashing, and the mipmaps keep the plane from aliasing towards the horizon.

The sky is smooth, so it is shaded at ``SkyDesc.resolution`` of the frame per axis into a target of its own
and scaled up over the viewport with bilinear filtering (``shaders/sky_upscale.frag``), still before the
effect draws. At 0.5, a quarter of the pixels run the sky shader; on llvmpipe at 1280x720 the sky went from
~13.8 to ~7-8 ms (the upscale is one texture lookup a pixel). The bench's ``sky`` section measures time
and error per resolution.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from OpenGL import GL

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.effects.base import SceneView
    from game.render.textures import Framebuffer, Texture
    from game.stages.stage import SkyDesc


CLOUD_TEXELS = 512  # the baked noise's side
CLOUD_PERIOD = 16  # first-octave noise cells across the texture: the clouds repeat every PERIOD * scale metres
CLOUD_OCTAVES = 5  # the finest has PERIOD * 2^4 cells: two texels each


def cloud_noise(size: int = CLOUD_TEXELS, period: int = CLOUD_PERIOD, octaves: int = CLOUD_OCTAVES,
                seed: int = 11) -> np.ndarray:
    """(size, size) float32 in [0, 1]: fbm of smoothstep-interpolated value noise, seamless when tiled.

    Octave k has ``period * 2^k`` lattice cells across and half the amplitude of the one before; lattice
    indices wrap, so the right edge continues the left one. Deterministic per ``seed``.
    """
    rng = np.random.default_rng(seed)
    centres = (np.arange(size) + 0.5) / size
    total = np.zeros((size, size))
    amplitude, weight = 0.5, 0.0
    for octave in range(octaves):
        cells = period << octave
        lattice = rng.random((cells, cells))
        x = centres * cells
        i0 = np.floor(x).astype(np.int64)
        f = x - i0
        s = f * f * (3.0 - 2.0 * f)
        i0 %= cells
        i1 = (i0 + 1) % cells
        rows0, rows1 = lattice[i0], lattice[i1]  # (size, cells): the lattice rows above and below each texel row
        top = rows0[:, i0] * (1.0 - s) + rows0[:, i1] * s
        bottom = rows1[:, i0] * (1.0 - s) + rows1[:, i1] * s
        total += amplitude * (top * (1.0 - s)[:, None] + bottom * s[:, None])
        weight += amplitude
        amplitude *= 0.5
    return (total / weight).astype(np.float32)


def sky_inverse_view_projection(view: np.ndarray, proj: np.ndarray) -> np.ndarray:
    """inverse(proj @ rotation part of view), float64: maps clip points to directions from the camera."""
    rotation = np.eye(4)
    rotation[:3, :3] = np.asarray(view, np.float64)[:3, :3]
    return np.linalg.inv(np.asarray(proj, np.float64) @ rotation)


class Sky:
    """A gradient sky (``kind = "gradient"``); owns its programs, an attribute-less vertex array per program and,
    below full resolution, the reduced-resolution target (made for the viewport's size, remade when it changes).
    """

    def __init__(self, ctx: RenderContext, desc: SkyDesc) -> None:
        if desc.kind != "gradient":
            raise ValueError(f"sky kind {desc.kind!r} draws nothing; make no Sky for it")
        self.ctx = ctx
        self.desc = desc
        self.noise: Texture | None = None
        self.low: Framebuffer | None = None
        self.triangle = self.upscale = self.upscale_program = None
        self.program = ctx.load_program("sky", defines={"SKY_CLOUDS": desc.clouds is not None})
        try:
            self.triangle = ctx.vertex_array(self.program, [], label="sky:triangle")
            if desc.resolution < 1.0:
                self.upscale_program = ctx.load_program("sky_upscale", vertex="sky")
                self.upscale = ctx.vertex_array(self.upscale_program, [], label="sky:upscale")
                self.upscale_program["u_sky"] = 0
            self._set_constants()
        except Exception:
            self.release()
            raise

    def _set_constants(self) -> None:
        desc, clouds = self.desc, self.desc.clouds
        self.program.update({"u_top": np.asarray(desc.top), "u_horizon": np.asarray(desc.horizon),
                             "u_bottom": np.asarray(desc.bottom)})
        if clouds is not None:
            self.noise = self.ctx.texture2d((CLOUD_TEXELS, CLOUD_TEXELS), 1, "f2", data=cloud_noise(),
                                            filter="mipmap", wrap="repeat", label="sky:clouds")
            # the texture repeats every CLOUD_PERIOD noise cells: one texture period is scale * CLOUD_PERIOD metres
            self.program.update({"u_cloud_coverage": clouds.coverage,
                                 "u_cloud_period_m": clouds.scale * CLOUD_PERIOD,
                                 "u_cloud_color": np.asarray(clouds.color), "u_cloud_height": clouds.height,
                                 "u_cloud_noise": 0})

    def render(self, view: SceneView) -> None:
        """Fill the bound framebuffer's viewport with the sky seen through ``view`` at ``view.time``."""
        ctx = self.ctx
        ctx.disable(GL.GL_DEPTH_TEST, GL.GL_CULL_FACE, GL.GL_BLEND)  # opaque: no read-modify-write per pixel
        ctx.depth_mask(False)
        low = None
        if self.upscale is not None:
            target, viewport = ctx.draw_framebuffer, ctx.viewport
            # the reduced target first: making its texture binds it, which would unbind the noise
            low = self._low_target(viewport[2:])
        program = self.program
        program["u_inv_view_proj"] = sky_inverse_view_projection(view.view, view.proj)
        if self.noise is not None:
            program["u_cloud_offset"] = np.asarray(self.desc.clouds.wind, np.float64) * float(view.time)
            self.noise.use(0)
        if low is None:
            self.triangle.render(vertices=3)
        else:
            low.use()
            self.triangle.render(vertices=3)
            ctx.bind_framebuffer(target)
            ctx.set_viewport(viewport)
            low.color[0].use(0)
            self.upscale.render(vertices=3)
        ctx.depth_mask(True)

    def _low_target(self, size: tuple[int, int]) -> Framebuffer:
        """The reduced-resolution colour target for a viewport of ``size`` (remade when the size changes)."""
        scale = self.desc.resolution
        low_size = (max(1, math.ceil(size[0] * scale)), max(1, math.ceil(size[1] * scale)))
        if self.low is None or self.low.size != low_size:
            self._release_low()
            color = self.ctx.texture2d(low_size, 4, filter="linear", label="sky:low")
            try:
                self.low = self.ctx.framebuffer([color], label="sky:low")
            except Exception:
                color.release()
                raise
        return self.low

    def _release_low(self) -> None:
        if self.low is not None:
            color = self.low.color[0]
            self.low.release()
            color.release()
            self.low = None

    def release(self) -> None:
        """Release the vertex arrays, the reduced-resolution target, the cloud texture and the programs."""
        self._release_low()
        for obj in (self.triangle, self.upscale, self.upscale_program, self.noise, self.program):
            if obj is not None:
                obj.release()
        self.triangle = self.upscale = self.upscale_program = self.noise = None
