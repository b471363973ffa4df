"""The sky dome: a full-screen gradient (with optional clouds) drawn first, behind every effect.

It needs no geometry: shaders/sky.* turn each pixel into its world-space view ray through the inverse of
projection x view-rotation and colour it by elevation. Depth test and depth writes are off, so whatever
the effect draws next covers it. The sky belongs to the stage, not to the toon or shadow effects.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from OpenGL import GL

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.effects.base import SceneView
    from game.scenes.stage import SkyDesc


def sky_inverse_view_projection(view: np.ndarray, proj: np.ndarray) -> np.ndarray:
    """inverse(proj @ rotation part of view), float64: maps clip points to directions from the camera."""
    rotation = np.eye(4)
    rotation[:3, :3] = np.asarray(view, np.float64)[:3, :3]
    return np.linalg.inv(np.asarray(proj, np.float64) @ rotation)


class Sky:
    """A gradient sky (``kind = "gradient"``); owns its program and an attribute-less vertex array."""

    def __init__(self, ctx: RenderContext, desc: SkyDesc) -> None:
        if desc.kind != "gradient":
            raise ValueError(f"sky kind {desc.kind!r} draws nothing; make no Sky for it")
        self.ctx = ctx
        self.desc = desc
        self.program = ctx.load_program("sky", defines={"SKY_CLOUDS": desc.clouds is not None})
        try:
            self.triangle = ctx.vertex_array(self.program, [], label="sky:triangle")
        except Exception:
            self.program.release()
            raise
        self.program.update({"u_top": np.asarray(desc.top), "u_horizon": np.asarray(desc.horizon),
                             "u_bottom": np.asarray(desc.bottom)})
        clouds = desc.clouds
        if clouds is not None:
            self.program.update({"u_cloud_coverage": clouds.coverage, "u_cloud_scale": clouds.scale,
                                 "u_cloud_color": np.asarray(clouds.color), "u_cloud_height": clouds.height})

    def render(self, view: SceneView) -> None:
        """Fill the bound framebuffer's viewport with the sky seen through ``view`` at ``view.time``."""
        ctx = self.ctx
        ctx.disable(GL.GL_DEPTH_TEST, GL.GL_CULL_FACE)
        ctx.depth_mask(False)
        program = self.program
        program["u_inv_view_proj"] = sky_inverse_view_projection(view.view, view.proj)
        if self.desc.clouds is not None:
            program["u_cloud_offset"] = np.asarray(self.desc.clouds.wind, np.float64) * float(view.time)
        self.triangle.render(vertices=3)
        ctx.depth_mask(True)

    def release(self) -> None:
        """Release the vertex array and the program."""
        self.triangle.release()
        self.program.release()
