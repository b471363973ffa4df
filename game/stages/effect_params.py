"""The effects' parameters as typed, GL-free data, checked when a stage file loads.

Each effect a stage may select has one row in ``EFFECT_PARAMS``: its name and the type that parses its
``[effect_params]`` table. The GL effects (``game.render.effects``) build from these types; the stage
loader, the ``stages`` command and the bench's argument parser read the same tables without OpenGL.
Adding a shadow filter means one row in ``SHADOW_FILTERS`` (its footprint radius) and its kernel in
``shaders/common/shadow_filters.glsl``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from game.messages import quoted
from game.numeric import NumberError, finite_float

__all__ = ["EFFECT_NAMES", "EFFECT_PARAMS", "FILTERS", "MAP_SIZES", "DYNAMIC_UPDATES", "DEFAULT_DYNAMIC_UPDATE",
           "PhongParams", "ShadowParams", "ToonParams", "parse_effect_params"]

# Shadow filter -> its footprint radius in texels (None: the poisson_radius parameter). The bias grows with
# it; the shader reads it as u_filter_radius. PCSS's is its smallest penumbra (its shader grows it per pixel).
SHADOW_FILTERS: dict[str, float | None] = {"none": 0.0, "bilinear": 1.0, "gauss3": 1.5, "poisson": None,
                                           "pcss": 1.0}
FILTERS = tuple(SHADOW_FILTERS)
MAP_SIZES = (256, 512, 1024, 2048, 4096)
DYNAMIC_UPDATES = ("blit", "copy", "redraw")  # how moving casters reach the cached map (see shadow_map.py)
DEFAULT_DYNAMIC_UPDATE = "blit"
SHADOW_OUTPUTS = ("color", "mask")
MAX_POISSON_TAPS = 64
MAX_OUTLINE_WIDTH_PX = 64.0


def _unknown(effect: str, params: Mapping[str, Any], known: tuple[str, ...], noun: str) -> None:
    unknown = sorted(map(str, set(params) - set(known)))
    if unknown:
        raise ValueError(f"{effect} effect: unknown {noun} {', '.join(unknown)}; known: {', '.join(known)}")


def _number(effect: str, key: str, value: Any, lo: float, hi: float = float("inf")) -> float:
    try:
        return finite_float(value, lo, hi)
    except NumberError as exc:
        raise ValueError(f"{effect} effect: {key} {exc}") from None


def _flag(effect: str, key: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{effect} effect: {key} must be true or false, got {value!r}")
    return value


def _coerce(key: str, value: Any, kind: type) -> Any:
    """``value`` as the shadow parameter's type (TOML gives ints for floats); anything else is a clear error."""
    number = isinstance(value, int | float) and not isinstance(value, bool)
    if kind is float and number:
        try:
            return float(value)
        except OverflowError:  # a 400-digit integer: not a finite number
            raise ValueError(f"shadow effect: {key} must be a finite number >= 0, got an integer of "
                             f"{len(str(abs(value)))} digits") from None
    if kind is int and number and (isinstance(value, int) or value.is_integer()):
        return int(value)
    if kind is str and isinstance(value, str):
        return value
    article = "an" if kind is int else "a"
    raise ValueError(f"shadow effect: {key} must be {article} {kind.__name__}, got {quoted(value)}")


@dataclass(frozen=True)
class PhongParams:
    """The Phong effect takes no parameters."""

    @classmethod
    def parse(cls, params: Mapping[str, Any]) -> PhongParams:
        if params:
            raise ValueError(f"phong effect: takes no parameters, got {', '.join(sorted(params))}")
        return cls()


@dataclass(frozen=True)
class ShadowParams:
    """The shadow effect's parameters (stage TOML ``[effect_params]`` keys), validated."""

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
        fields = {f.name: type(f.default) for f in dataclasses.fields(cls)}
        _unknown("shadow", params, tuple(fields), "parameter(s)")
        p = cls(**{key: _coerce(key, value, fields[key]) for key, value in params.items()})
        p._check()
        return p

    def _check(self) -> None:
        choices = {"map_size": MAP_SIZES, "filter": FILTERS, "dynamic_update": DYNAMIC_UPDATES,
                   "output": SHADOW_OUTPUTS}
        for key, allowed in choices.items():
            if getattr(self, key) not in allowed:
                raise ValueError(f"shadow effect: {key} must be one of {allowed}, got {quoted(getattr(self, key))}")
        if not 1 <= self.poisson_taps <= MAX_POISSON_TAPS:
            raise ValueError(f"shadow effect: poisson_taps must be 1..{MAX_POISSON_TAPS}, "
                             f"got {quoted(self.poisson_taps)}")
        for key in ("bias_slope", "bias_constant", "normal_offset", "poisson_radius", "light_size",
                    "pcss_max_radius"):
            try:
                finite_float(getattr(self, key), 0.0)
            except NumberError:
                raise ValueError(f"shadow effect: {key} must be a finite number >= 0, "
                                 f"got {getattr(self, key)!r}") from None

    @property
    def radius(self) -> float:
        """The filter's base footprint radius in texels."""
        radius = SHADOW_FILTERS[self.filter]
        return self.poisson_radius if radius is None else radius

    @property
    def bias(self) -> tuple[float, float, float]:
        """(polygon offset factor, polygon offset units, normal offset in texels), grown with the radius.

        The shader applies the normal offset's growth itself (PCSS per pixel, with its penumbra radius);
        the value here is the one at the filter's base radius.
        """
        growth = 1.0 + self.radius  # a wider kernel reads depths further away on a sloped receiver
        return self.bias_slope * growth, self.bias_constant * growth, self.normal_offset * growth


RampSource = Path | np.ndarray | None  # a PNG (resolved inside the stage's root), an array, or the preset


@dataclass(frozen=True)
class ToonParams:
    """The toon effect's parameters; the ramps stay sources here (the GL effect loads and uploads them)."""

    diffuse_ramp: RampSource = None  # None: the 3-band diffuse preset
    specular_ramp: RampSource = None  # None: the 2-band specular preset
    outline_width_px: float = 2.0
    outline_color: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    edges: bool = False
    crease_deg: float = 45.0  # the facet angle the edge pass inks

    @classmethod
    def parse(cls, params: Mapping[str, Any]) -> ToonParams:
        """Validate the stage's effect params; one clear ValueError per problem."""
        e = "toon"
        _unknown(e, params, tuple(f.name for f in dataclasses.fields(cls)), "params")
        d = cls()
        return cls(
            diffuse_ramp=_ramp_source(params.get("diffuse_ramp")),
            specular_ramp=_ramp_source(params.get("specular_ramp")),
            outline_width_px=_number(e, "outline_width_px", params.get("outline_width_px", d.outline_width_px),
                                     0.0, MAX_OUTLINE_WIDTH_PX),
            outline_color=_color(params.get("outline_color", d.outline_color[:3])),
            edges=_flag(e, "edges", params.get("edges", d.edges)),
            crease_deg=_number(e, "crease_deg", params.get("crease_deg", d.crease_deg), 1.0, 179.0),
        )


def _color(value: Any) -> tuple[float, float, float, float]:
    if isinstance(value, str):
        text = value.removeprefix("#")
        if len(text) != 6 or any(c not in "0123456789abcdefABCDEF" for c in text):
            raise ValueError(f"toon effect: outline_color {value!r} is not '#rrggbb'")
        return (*(int(text[i:i + 2], 16) / 255.0 for i in (0, 2, 4)), 1.0)
    if isinstance(value, str | bytes) or not hasattr(value, "__len__") or len(value) not in (3, 4):
        raise ValueError(f"toon effect: outline_color must be 3 or 4 numbers or '#rrggbb', got {value!r}")
    try:
        rgba = [finite_float(v, 0.0, 1.0) for v in value]
    except NumberError:
        raise ValueError(f"toon effect: outline_color must be 3 or 4 numbers in [0, 1], got {value!r}") from None
    return (rgba[0], rgba[1], rgba[2], rgba[3] if len(rgba) == 4 else 1.0)


def _ramp_source(value: Any) -> RampSource:
    if value is None or isinstance(value, np.ndarray):
        return value
    if isinstance(value, str | Path):
        return Path(value)
    raise ValueError(f"toon effect: a ramp must be a PNG path or a (W, 4) uint8 array, got {type(value).__name__}")


# effect name -> the type of its parameters; game.render.effects registers one GL class per name (a test
# keeps the two tables equal)
EFFECT_PARAMS: dict[str, type[PhongParams] | type[ShadowParams] | type[ToonParams]] = {
    "phong": PhongParams, "toon": ToonParams, "shadow": ShadowParams}
EFFECT_NAMES = tuple(EFFECT_PARAMS)

EffectParams = PhongParams | ShadowParams | ToonParams


def parse_effect_params(effect: str, params: Mapping[str, Any]) -> EffectParams:
    """The typed parameters of ``effect``; ValueError names the key and the allowed values."""
    if effect not in EFFECT_PARAMS:
        raise ValueError(f"effect {effect!r} is not one of {', '.join(EFFECT_NAMES)}")
    return EFFECT_PARAMS[effect].parse(params)
