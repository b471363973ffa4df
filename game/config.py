"""Typed settings with their defaults in one place, saved as TOML (only the differences).

Loaded in ``main()`` (never at import). A broken or unreadable settings file gives
one clear warning naming the file, and the defaults are used in memory.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from game.atomic import write_text_atomic
from game.chart.scroll import X_RANGE, SpeedMod
from game.input.keyboard import BindingError, KeyBindings
from game.numeric import NumberError, finite_float
from game.play.presets import JUDGE_PRESETS

# Shadow quality presets: (map size, filter) given to stages with the shadow effect; "stage" keeps the stage's own.
# graphics presets over every stage's own setting, each on the benchmark's Pareto front (docs/bench)
SHADOW_PRESETS: dict[str, tuple[int, str]] = {"low": (512, "bilinear"), "medium": (1024, "bilinear"),
                                              "high": (4096, "gauss3")}
SHADOW_QUALITIES = ("stage", *SHADOW_PRESETS)
SPEED_SETTINGS = ("speed_p1", "speed_p2")  # one speed mod a player, by player number
_LEGACY_SPEED = "scroll_speed"  # the one XMod both players shared before speed mods (read, never written)
RESOLUTIONS = ((800, 600), (1024, 768), (1280, 720), (1600, 900), (1920, 1080), (2560, 1440))


@dataclass
class Settings:
    """Everything a player can change. Defaults here are the only defaults."""

    audio_offset_ms: float = 0.0  # added to the song time: positive = notes are judged later
    visual_delay_ms: float = 0.0  # shifts only what is drawn, not the judging
    speed_p1: str = "2x"  # player 1's speed mod as StepMania writes it: 2x (XMod), C450 (CMod), M600 (MMod)
    speed_p2: str = "2x"
    judge_preset: str = "stepmania"
    judge_scale: float = 1.0  # timing-window scale (judge difficulty)
    fail_enabled: bool = True
    volume: float = 0.8
    width: int = 1280
    height: int = 720
    fullscreen: bool = False
    vsync: bool = True
    default_stage: str = "simple"  # shown for songs that name no stage of their own (#CAM2DANCESTAGE)
    shadow_quality: str = "stage"  # one of SHADOW_QUALITIES
    outlines: bool = True  # toon stages draw their ink outlines
    bindings: dict[str, Any] = field(default_factory=dict)  # {"p1": {"left": "a"}}: overrides only


_CHECKS = {
    "judge_scale": lambda v: 0.1 <= v <= 5,
    "volume": lambda v: 0.0 <= v <= 1.0,
    "width": lambda v: 160 <= v <= 16384,
    "height": lambda v: 120 <= v <= 16384,
    "judge_preset": lambda v: v in JUDGE_PRESETS,
    "audio_offset_ms": lambda v: abs(v) <= 2000,
    "visual_delay_ms": lambda v: abs(v) <= 2000,
    "default_stage": lambda v: bool(v.strip()),
    "shadow_quality": lambda v: v in SHADOW_QUALITIES,
}


class SettingsError(ValueError):
    """A settings file that cannot be used; the message names the file."""


def validated(name: str, value: Any) -> Any:
    """``value`` checked (and coerced) as the setting ``name``; ValueError says what is wrong."""
    return _coerce(name, value, getattr(Settings(), name))


def _coerce(name: str, value: Any, default: Any) -> Any:
    """Check one value against the type of its default and its range."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"'{name}' must be true or false")
    elif isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise ValueError(f"'{name}' must be a finite number")
        value = float(value)
    elif isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"'{name}' must be an integer")
    elif isinstance(default, str):
        if not isinstance(value, str):
            raise ValueError(f"'{name}' must be a string")
    elif isinstance(default, dict):
        if not isinstance(value, dict):
            raise ValueError(f"'{name}' must be a table")
        try:
            KeyBindings.from_dict(value)
        except BindingError as exc:
            raise ValueError(str(exc)) from None
        value = dict(value)
    if name in SPEED_SETTINGS:
        try:
            value = str(SpeedMod.parse(value))
        except ValueError as exc:
            raise ValueError(f"'{name}': {exc}") from None
    check = _CHECKS.get(name)
    if check is not None and not check(value):
        raise ValueError(f"'{name}' = {value!r} is out of range")
    return value


def settings_from_dict(data: dict[str, Any]) -> tuple[Settings, list[str]]:
    """Build settings from parsed TOML; bad or unknown entries are skipped with a warning each."""
    defaults = Settings()
    values: dict[str, Any] = {}
    warnings: list[str] = []
    known = {f.name for f in dataclasses.fields(Settings)}
    data = _with_legacy_speed(data, warnings)
    for name, value in data.items():
        if name not in known:
            warnings.append(f"unknown setting '{name}' ignored")
            continue
        try:
            values[name] = _coerce(name, value, getattr(defaults, name))
        except ValueError as exc:
            warnings.append(f"{exc}; using the default")
    return dataclasses.replace(defaults, **values), warnings


def _with_legacy_speed(data: dict[str, Any], warnings: list[str]) -> dict[str, Any]:
    """A settings file from before speed mods: its ``scroll_speed`` multiplier becomes both players' XMod."""
    if _LEGACY_SPEED not in data:
        return data
    data = dict(data)
    old = data.pop(_LEGACY_SPEED)
    try:
        mod = str(SpeedMod("x", finite_float(old, *X_RANGE)))
    except NumberError as exc:
        warnings.append(f"'{_LEGACY_SPEED}' {exc}; using the default")
        return data
    for name in SPEED_SETTINGS:
        data.setdefault(name, mod)
    return data


def speed_mods(settings: Settings) -> tuple[SpeedMod, ...]:
    """Each player's speed mod (validated when the settings were read)."""
    return tuple(SpeedMod.parse(getattr(settings, name)) for name in SPEED_SETTINGS)


def load_settings(path: Path) -> tuple[Settings, list[str]]:
    """Read settings from ``path``; a missing file means defaults, a broken one a warning and defaults."""
    if not path.exists():
        return Settings(), []
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError) as exc:
        return Settings(), [f"{path}: cannot read settings ({exc}); using defaults"]
    settings, warnings = settings_from_dict(data)
    return settings, [f"{path}: {w}" for w in warnings]


def key_bindings(settings: Settings) -> KeyBindings:
    """The key bindings: defaults with the player's overrides (validated when loaded)."""
    return KeyBindings.from_dict(settings.bindings)


def settings_diff(settings: Settings) -> dict[str, Any]:
    """Only the values that differ from the defaults (what gets written)."""
    defaults = dataclasses.asdict(Settings())
    return {k: v for k, v in dataclasses.asdict(settings).items() if defaults[k] != v}


def save_settings(settings: Settings, path: Path) -> None:
    """Write the non-default settings atomically (the old file survives a crash mid-write); raises OSError."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, tomli_w.dumps(settings_diff(settings)))


def effect_overrides(settings: Settings) -> dict[str, dict[str, Any]]:
    """Effect parameters the graphics settings impose, by effect name (none for a stage's own look)."""
    overrides: dict[str, dict[str, Any]] = {}
    if settings.shadow_quality in SHADOW_PRESETS:
        size, kind = SHADOW_PRESETS[settings.shadow_quality]
        overrides["shadow"] = {"map_size": size, "filter": kind}
    if not settings.outlines:
        overrides["toon"] = {"outline_width_px": 0.0}
    return overrides


def bind_key(bindings: Mapping[str, Any], player: int, panel: int, code: int) -> tuple[dict[str, Any],
                                                                                       tuple[int, int] | None]:
    """Bind key ``code`` alone to (player, panel); returns the new overrides and the action it was taken from.

    A key already bound elsewhere is swapped: that action gets the keys this one had, so no key is bound twice
    and no action loses its keys silently.
    """
    keys = dict(KeyBindings.from_dict(bindings).keys)
    target = (player, panel)
    old = [k for k, v in keys.items() if v == target]
    other = keys.get(code)
    moved = other if other is not None and other != target else None
    for k in old:
        if moved is not None:
            keys[k] = moved
        else:
            del keys[k]
    keys[code] = target
    full = KeyBindings(keys).to_dict()
    defaults = KeyBindings.default().to_dict()
    overrides = {p: {name: v for name, v in row.items() if defaults[p][name] != v} for p, row in full.items()}
    return {p: row for p, row in overrides.items() if row}, moved
