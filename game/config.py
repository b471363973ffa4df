"""Typed settings with their defaults in one place, saved as TOML (only the differences).

Loaded in ``main()`` (never at import). Nothing the player saved is lost: a settings file that is not TOML
(or not UTF-8) is renamed ``settings.toml.corrupt-<time>`` with one warning naming both, and the defaults are
used; an entry that cannot be used (out of range, a setting this version does not know) is a warning, and is
written back unchanged when the settings are saved, unless the player set that option since. A path that is
not a regular file (a FIFO, a folder) or cannot be read is never read past, renamed or replaced.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import tomli_w

from game.atomic import write_text_atomic
from game.chart.notes import PANEL_NAMES
from game.chart.scroll import X_RANGE, SpeedMod
from game.input.keyboard import MENU_BUTTONS, BindingError, KeyBindings
from game.numeric import NumberError, bounded_int, finite_float
from game.play.presets import JUDGE_PRESETS
from game.userfile import read_user_text

# Shadow quality presets: (map size, filter) given to stages with the shadow effect; "stage" keeps the stage's own.
# graphics presets over every stage's own setting, each on the benchmark's Pareto front (docs/bench)
SHADOW_PRESETS: dict[str, tuple[int, str]] = {"low": (512, "bilinear"), "medium": (1024, "bilinear"),
                                              "high": (4096, "gauss3")}
SHADOW_QUALITIES = ("stage", *SHADOW_PRESETS)
SPEED_SETTINGS = ("speed_p1", "speed_p2")  # one speed mod a player, by player number
_LEGACY_SPEED = "scroll_speed"  # the one XMod both players shared before speed mods (read, never written)
TIMING_INDICATORS = ("off", "on", "ms")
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
    timing_indicator: str = "off"  # under the receptors: off, "on" (early/late and the error bar), "ms" (and ms)
    bindings: dict[str, Any] = field(default_factory=dict)  # {"p1": {"left": "a"}}: overrides only


# the range of every numeric setting (each checked by game.numeric, the one validator)
_RANGES: dict[str, tuple[float, float]] = {
    "judge_scale": (0.1, 5.0), "volume": (0.0, 1.0),
    "width": (160, 16384), "height": (120, 16384),
    "audio_offset_ms": (-2000.0, 2000.0), "visual_delay_ms": (-2000.0, 2000.0),
}
_CHECKS = {
    "judge_preset": lambda v: v in JUDGE_PRESETS,
    "default_stage": lambda v: bool(v.strip()),
    "shadow_quality": lambda v: v in SHADOW_QUALITIES,
    "timing_indicator": lambda v: v in TIMING_INDICATORS,
}
SETTINGS_READ_LIMIT = 1 << 20  # bytes: a settings file is a few hundred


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
    elif isinstance(default, float | int):
        lo, hi = _RANGES.get(name, (None, None))
        try:
            if isinstance(default, float):
                value = finite_float(value, -math.inf if lo is None else lo, math.inf if hi is None else hi)
            else:
                value = bounded_int(value, lo, hi)
        except NumberError as exc:
            raise ValueError(f"'{name}' {exc}") from None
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
            warnings.append(f"unknown setting {name!r:.60} ignored (it stays in the file)")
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


class _Broken(Exception):
    """The file is there and readable but is not a settings file (not UTF-8, not TOML)."""


def _read_entries(path: Path) -> dict[str, Any] | None:
    """The TOML table in ``path``; None when there is no file. Raises _Broken, or OSError when it cannot be
    read (not a regular file among them): such a file must be left as it is."""
    try:
        text = read_user_text(path, SETTINGS_READ_LIMIT)
    except (FileNotFoundError, NotADirectoryError):
        return None
    except UnicodeDecodeError as exc:
        raise _Broken(f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _Broken(f"not valid TOML: {exc}") from None
    except RecursionError:
        raise _Broken("not valid TOML: nested too deeply") from None


def _set_aside(path: Path, problem: str) -> str:
    """Rename the broken file out of the way (never delete it); the one line that says so."""
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%S%f")
    aside = path.with_name(f"{path.name}.corrupt-{stamp}")
    try:
        path.rename(aside)
    except OSError as exc:
        return f"{path}: settings file is broken ({problem}) and could not be renamed ({exc.strerror or exc}); " \
               f"using defaults, and it will not be replaced"
    return f"{path}: settings file is broken ({problem}); kept as {aside.name}; using defaults"


def load_settings(path: Path) -> tuple[Settings, list[str]]:
    """Read settings from ``path``: a missing file means defaults; a broken one is kept aside (a warning,
    defaults); an unreadable one a warning and defaults; a bad entry a warning and that setting's default."""
    try:
        data = _read_entries(path)
    except _Broken as exc:
        return Settings(), [_set_aside(path, str(exc))]
    except OSError as exc:
        return Settings(), [f"{path}: cannot read settings ({exc.strerror or exc}); using defaults"]
    if data is None:
        return Settings(), []
    settings, warnings = settings_from_dict(data)
    return settings, [f"{path}: {w}" for w in warnings]


def key_bindings(settings: Settings) -> KeyBindings:
    """The key bindings: defaults with the player's overrides (validated when loaded)."""
    return KeyBindings.from_dict(settings.bindings)


def settings_diff(settings: Settings) -> dict[str, Any]:
    """Only the values that differ from the defaults (what gets written)."""
    defaults = dataclasses.asdict(Settings())
    return {k: v for k, v in dataclasses.asdict(settings).items() if defaults[k] != v}


def _unused_entries(data: Mapping[str, Any], settings: Settings) -> dict[str, Any]:
    """The entries of a settings file that gave no setting (unknown, or a bad value of an option still at its
    default): saved again as they are, so a newer version's options and a player's typo are not lost."""
    defaults = Settings()
    known = {f.name for f in dataclasses.fields(Settings)}
    kept: dict[str, Any] = {}
    for name, value in data.items():
        if name == _LEGACY_SPEED:  # read as the speed mods when usable (they are written instead), else kept
            if not _with_legacy_speed({name: value}, []).get(SPEED_SETTINGS[0]):
                kept[name] = value
        elif name not in known:
            kept[name] = value
        elif getattr(settings, name) == getattr(defaults, name):
            try:
                _coerce(name, value, getattr(defaults, name))
            except ValueError:
                kept[name] = value
    return kept


def save_settings(settings: Settings, path: Path) -> list[str]:
    """Write the non-default settings atomically (the old file survives a crash mid-write), with the entries of
    the file there that gave no setting; returns notices (a broken file there was kept aside first).

    Raises OSError, writing nothing, when the file there cannot be read or is not a regular file, or when a broken
    one cannot be renamed: what the player saved is never replaced unread.
    """
    notices: list[str] = []
    try:
        existing = _read_entries(path) or {}
    except _Broken as exc:
        notice = _set_aside(path, str(exc))
        if path.exists():
            raise OSError(f"{path} is broken and could not be kept aside; not replacing it") from None
        notices.append(notice)
        existing = {}
    document = {**_unused_entries(existing, settings), **settings_diff(settings)}
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, tomli_w.dumps(document))
    return notices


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
    old = KeyBindings.from_dict(bindings)
    return _overrides(KeyBindings(keys, old.pads, old.menu)), moved


def bind_pad(bindings: Mapping[str, Any], player: int, learned: Mapping[str, str]) -> dict[str, Any]:
    """Bind pad controls to ``player``'s actions (``learned``: "left"/"down"/"up"/"right"/"start"/"back" ->
    control); the player's other pad controls go, keys stay, and a learned control bound elsewhere moves here."""
    old = KeyBindings.from_dict(bindings)
    new = set(learned.values())
    pads = {c: t for c, t in old.pads.items() if t[0] != player and c not in new}
    menu = {c: t for c, t in old.menu.items() if t[0] != player and c not in new}
    for action, control in learned.items():
        if action in MENU_BUTTONS:
            menu[control] = (player, action)
        else:
            pads[control] = (player, PANEL_NAMES.index(action))
    return _overrides(KeyBindings(old.keys, pads, menu))


def _overrides(full: KeyBindings) -> dict[str, Any]:
    """The bindings table as settings keep it: only what differs from the defaults."""
    table = full.to_dict()
    defaults = KeyBindings.default().to_dict()
    overrides = {p: {name: v for name, v in row.items() if defaults[p].get(name) != v} for p, row in table.items()}
    return {p: row for p, row in overrides.items() if row}
