"""The Phong effect: per-fragment Phong lighting under the stage's spotlight, one pass, no shadows.

Pass ``lit``: every item drawn once with shaders/phong.* (common/lighting.glsl's equations). It takes no
parameters. ``render`` leaves depth test and culling off and blending on (the context's 2D default), so
the track and HUD can be drawn on top.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

from OpenGL import GL

from game.render.effects.base import DrawItem, Effect, SceneView, draw_lit_items, light_uniforms

if TYPE_CHECKING:
    from game.render.context import RenderContext


class PhongEffect(Effect):
    """Classic Phong shading: the reference look the toon and shadow effects build on."""

    name: ClassVar[str] = "phong"
    passes: ClassVar[tuple[str, ...]] = ("lit",)

    def __init__(self, ctx: RenderContext, params: Mapping[str, Any]) -> None:
        super().__init__(ctx, params)
        if self.params:
            raise ValueError(f"phong effect: takes no parameters, got {', '.join(sorted(self.params))}")
        self.program = ctx.load_program("phong")
        self.program["u_texture"] = 0

    def render(self, items: Sequence[DrawItem], view: SceneView) -> list[str]:
        """Draw ``items`` lit into the bound framebuffer (depth-tested; back faces of closed items culled)."""
        ctx = self.ctx
        ctx.enable(GL.GL_DEPTH_TEST)
        ctx.disable(GL.GL_BLEND)  # open meshes (planes, quads) are drawn on both sides, closed ones front only
        ctx.depth_mask(True)
        program = self.program
        program.update({"u_view": view.view, "u_proj": view.proj, **light_uniforms(view.light, view.view)})
        draw_lit_items(program, items, view)
        ctx.disable(GL.GL_DEPTH_TEST)
        ctx.enable(GL.GL_BLEND)
        return ["lit"]

    def release(self) -> None:
        """Release the program (meshes and textures belong to the stage)."""
        self.program.release()
