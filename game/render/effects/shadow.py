"""The shadow-mapped effect: Phong under one spotlight, with shadows from a (cached) depth map.

Passes: ``shadow_map`` (static casters' depth, only when the light or the static geometry changed),
``shadow_dynamic`` (moving casters added to the map, every frame that has any) and ``lit``. No outline pass.
The filter is a ``#define`` variant of one lit shader (``shaders/common/shadow_filters.glsl``); its radius a
uniform. The parameters are the GL-free ``game.stages.effect_params.ShadowParams``, checked when a stage loads.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from OpenGL import GL

from game.render.effects.base import DrawItem, Effect, SceneView, draw_lit_items, light_uniforms
from game.render.shadow_map import (
    TEXTURE_FROM_CLIP,
    DepthSampler,
    ShadowMapPass,
    light_key,
    light_view_projection,
    poisson_disk,
    texel_world_scale,
)
from game.stages.effect_params import FILTERS, SHADOW_OUTPUTS, ShadowParams

if TYPE_CHECKING:
    from game.render.context import RenderContext

__all__ = ["FILTERS", "OUTPUTS", "ShadowEffect", "ShadowParams"]

OUTPUTS = SHADOW_OUTPUTS
MAP_UNIT, DEPTH_UNIT = 1, 2  # unit 0 is the material texture


class ShadowEffect(Effect):
    """Shadow-mapped Phong lighting; see the module docstring for the passes."""

    name: ClassVar[str] = "shadow"
    passes: ClassVar[tuple[str, ...]] = ("shadow_map", "shadow_dynamic", "lit")

    def __init__(self, ctx: RenderContext, params: Mapping[str, Any]) -> None:
        super().__init__(ctx, params)
        self.settings = p = ShadowParams.parse(params)
        self._light_key: tuple[float, ...] | None = None
        self._light_vp: np.ndarray | None = None
        slope, constant, _ = p.bias
        self.shadow_map = ShadowMapPass(ctx, p.map_size, slope, constant, p.dynamic_update)
        defines = {f"SHADOW_FILTER_{p.filter.upper()}": True, "POISSON_TAPS": p.poisson_taps,
                   "SHADOW_MASK": p.output == "mask"}
        try:
            self.program = ctx.load_program("shadow_lit", defines=defines)
        except BaseException:  # e.g. a shader error: the map made above must not outlive the failure
            self.shadow_map.release()
            raise
        self.depth_sampler = DepthSampler(ctx, label="shadow:raw-depth")
        self.white = ctx.texture2d((1, 1), 4, data=np.full((1, 1, 4), 255, np.uint8), label="shadow:white")
        program = self.program
        program["u_texture"] = 0
        program["u_shadow_map"] = MAP_UNIT
        program["u_shadow_depth"] = DEPTH_UNIT
        program["u_shadow_size"] = float(p.map_size)
        program["u_normal_offset"] = p.normal_offset
        program["u_filter_radius"] = p.radius
        program["u_poisson"] = poisson_disk(p.poisson_taps)
        program["u_light_size"] = p.light_size
        program["u_pcss_max_radius"] = max(p.pcss_max_radius * p.map_size, 1.0)

    @property
    def static_renders(self) -> int:
        """How often the static casters' map was rendered."""
        return self.shadow_map.static_renders

    @property
    def dynamic_updates(self) -> int:
        """How many frames added moving casters to the map."""
        return self.shadow_map.dynamic_updates

    def invalidate_static(self) -> None:
        """The static geometry or the light changed: the next frame re-renders the static map."""
        self.shadow_map.invalidate()

    def render(self, items: Sequence[DrawItem], view: SceneView) -> list[str]:
        """Update the shadow map as needed, then draw ``items`` lit into the caller's framebuffer."""
        ctx = self.ctx
        light = view.light
        key = light_key(light)
        if key != self._light_key:  # the light's matrices, made again only when the light changes
            self._light_key, self._light_vp = key, light_view_projection(light)
        light_vp = self._light_vp
        static = [item for item in items if item.casts_shadow and item.static]
        moving = [item for item in items if item.casts_shadow and not item.static]
        target = ctx.draw_framebuffer
        viewport = ctx.viewport
        ran = self.shadow_map.update(static, moving, light_vp, self._light_key)
        if ran:
            ctx.invalidate_framebuffer_binding()
            ctx.bind_framebuffer(target)
            ctx.set_viewport(viewport)
        self._lit(items, view, light_vp)
        return [*ran, "lit"]

    def _lit(self, items: Sequence[DrawItem], view: SceneView, light_vp: np.ndarray) -> None:
        ctx, program, light = self.ctx, self.program, view.light
        ctx.enable(GL.GL_DEPTH_TEST)
        ctx.disable(GL.GL_BLEND)
        ctx.depth_mask(True)
        view_inverse = np.linalg.inv(view.view)
        program["u_view"] = view.view
        program["u_proj"] = view.proj
        program["u_view_inverse"] = view_inverse
        program["u_eye_to_shadow"] = TEXTURE_FROM_CLIP @ light_vp @ view_inverse
        program["u_shadow_texel"] = texel_world_scale(light, self.settings.map_size)
        program["u_shadow_depth_range"] = (float(light.near), float(light.far))
        program.update(light_uniforms(light, view.view))
        texture = self.shadow_map.texture
        texture.use(MAP_UNIT)
        texture.use(DEPTH_UNIT)
        self.depth_sampler.bind(DEPTH_UNIT)
        draw_lit_items(program, items, view, fallback=self.white)
        self.depth_sampler.unbind(DEPTH_UNIT)

    def release(self) -> None:
        """Release the shadow map pass, the lit program, the sampler and the fallback texture."""
        self.shadow_map.release()
        for obj in (self.program, self.depth_sampler, self.white):
            obj.release()
