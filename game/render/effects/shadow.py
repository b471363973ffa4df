"""The shadow-mapped effect: Phong under one spotlight, with shadows from a (cached) depth map.

Passes: ``shadow_map`` (static casters' depth, only when the light or the static geometry changed),
``shadow_dynamic`` (moving casters added to the map, every frame that has any) and ``lit``. No outline pass.
The filter is a ``#define`` variant of one lit shader (``shaders/common/shadow_filters.glsl``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from OpenGL import GL

from game.numeric import NumberError, _shown, finite_float
from game.render.effects.base import DrawItem, Effect, SceneView, draw_lit_items, light_uniforms
from game.render.shadow_map import (
    DEFAULT_DYNAMIC_UPDATE,
    DYNAMIC_UPDATES,
    MAP_SIZES,
    TEXTURE_FROM_CLIP,
    DepthSampler,
    ShadowMapPass,
    light_key,
    light_view_projection,
    poisson_disk,
    texel_world_scale,
)

if TYPE_CHECKING:
    from game.render.context import RenderContext

FILTERS = ("none", "bilinear", "gauss3", "poisson", "pcss")
# The filter's footprint radius in texels; the bias grows with it (see shadow_filters.glsl). Poisson uses
# its poisson_radius parameter; PCSS its smallest penumbra (its shader grows the normal offset per pixel).
BASE_RADIUS = {"none": 0.0, "bilinear": 1.0, "gauss3": 1.5, "pcss": 1.0}
OUTPUTS = ("color", "mask")
MAP_UNIT, DEPTH_UNIT = 1, 2  # unit 0 is the material texture
MAX_POISSON_TAPS = 64


@dataclass(frozen=True)
class ShadowParams:
    """The shadow effect's parameters (stage TOML ``[effect]`` keys), validated."""

    # Chosen from the benchmark's Pareto front of the synthetic stage-sized scene (docs/bench): the front's
    # least coverage error on llvmpipe and on the H100 (2048 maps had more there, their larger bias); the
    # front's knee, gauss3 512, saves ~0.1 ms of GPU time for a third more error. A stage with its own light
    # and extent names its setting in its TOML (Stonehenge: bilinear 2048, from its own front).
    map_size: int = 1024
    filter: str = "poisson"
    # Bias defaults, measured (tests/gl/test_shadow.py): the slope-scaled polygon offset alone removes acne on
    # planes at any angle; a small normal offset is kept for curved, low-poly receivers. Larger values lose
    # the shadows of thin casters (a 0.1-thick plate vanishes at 256 with every filter but "none").
    bias_slope: float = 1.0  # polygon offset factor (x depth slope), times (1 + filter radius)
    bias_constant: float = 2.0  # polygon offset units (smallest depth steps), times (1 + filter radius)
    normal_offset: float = 0.5  # texels along the normal at grazing light, times (1 + filter radius)
    poisson_taps: int = 16
    poisson_radius: float = 2.5  # texels
    light_size: float = 0.4  # pcss: world width of the light
    pcss_max_radius: float = 0.02  # pcss: fraction of the map side
    dynamic_update: str = DEFAULT_DYNAMIC_UPDATE
    output: str = "color"  # "mask": visibility and world position/normal for tests

    @classmethod
    def parse(cls, params: Mapping[str, Any]) -> ShadowParams:
        """Parameters from a mapping; unknown keys or bad values raise ValueError naming the key."""
        fields = cls.__dataclass_fields__
        unknown = sorted(set(params) - set(fields))
        if unknown:
            raise ValueError(f"shadow effect: unknown parameter(s) {unknown}; known: {sorted(fields)}")
        values = {key: _coerce(key, value, type(getattr(cls, key))) for key, value in params.items()}
        p = cls(**values)
        p._check()
        return p

    def _check(self) -> None:
        choices = {"map_size": MAP_SIZES, "filter": FILTERS, "dynamic_update": DYNAMIC_UPDATES,
                   "output": OUTPUTS}
        for key, allowed in choices.items():
            if getattr(self, key) not in allowed:
                raise ValueError(f"shadow effect: {key} must be one of {allowed}, got {_shown(getattr(self, key))}")
        if not 1 <= self.poisson_taps <= MAX_POISSON_TAPS:
            raise ValueError(f"shadow effect: poisson_taps must be 1..{MAX_POISSON_TAPS}, "
                             f"got {_shown(self.poisson_taps)}")
        for key in ("bias_slope", "bias_constant", "normal_offset", "poisson_radius", "light_size",
                    "pcss_max_radius"):
            value = getattr(self, key)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"shadow effect: {key} must be a finite number >= 0, got {value!r}")

    @property
    def radius(self) -> float:
        """The filter's base footprint radius in texels."""
        return BASE_RADIUS.get(self.filter, self.poisson_radius)

    @property
    def bias(self) -> tuple[float, float, float]:
        """(polygon offset factor, polygon offset units, normal offset in texels), grown with the radius.

        The shader applies the normal offset's growth itself (PCSS per pixel, with its penumbra radius);
        the value here is the one at the filter's base radius.
        """
        growth = 1.0 + self.radius  # a wider kernel reads depths further away on a sloped receiver
        return self.bias_slope * growth, self.bias_constant * growth, self.normal_offset * growth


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


def _coerce(key: str, value: Any, kind: type) -> Any:
    """``value`` as the parameter's type (TOML gives ints for floats); anything else is a clear error."""
    if kind is float and isinstance(value, int | float) and not isinstance(value, bool):
        try:
            return finite_float(value)  # a 400-digit integer overflows float(): refused here, with its key
        except NumberError as exc:
            raise ValueError(f"shadow effect: {key} {exc}") from None
    if kind is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind is int and isinstance(value, float) and math.isfinite(value) and value.is_integer():
        return int(value)
    if kind is str and isinstance(value, str):
        return value
    article = "an" if kind is int else "a"
    raise ValueError(f"shadow effect: {key} must be {article} {kind.__name__}, got {_shown(value)}")
