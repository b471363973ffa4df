"""The rows of the options screen: what each shows and how Left/Right changes it (no drawing here)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from game.chart.notes import PANEL_NAMES
from game.chart.scroll import SpeedMod
from game.config import (
    RESOLUTIONS,
    SHADOW_PRESETS,
    SHADOW_QUALITIES,
    SPEED_SETTINGS,
    TIMING_INDICATORS,
    Settings,
    key_bindings,
)
from game.input.keyboard import key_name
from game.play.presets import JUDGE_PRESETS
from game.play.sync_offset import stepmania_global_offset_s

Names = Callable[[], Sequence[str]]
SHADOW_LABELS = (("stage", "as the stage says"),
                 *((name, f"{name} ({size}, {kind})") for name, (size, kind) in SHADOW_PRESETS.items()))


@dataclass(frozen=True)
class NumberRow:
    """A number moved by ``step`` (ten steps with Shift) within [low, high]."""

    label: str
    attr: str
    step: float
    low: float
    high: float
    fmt: str
    also: Callable[[float], str] | None = None  # what else the value means, shown after it

    def value(self, settings: Settings) -> str:
        value = getattr(settings, self.attr)
        shown = self.fmt.format(value)
        return shown if self.also is None else f"{shown}  ({self.also(value)})"

    def adjust(self, settings: Settings, direction: int, big: bool) -> None:
        value = getattr(settings, self.attr) + direction * self.step * (10 if big else 1)
        setattr(settings, self.attr, round(min(self.high, max(self.low, value)), 6))


@dataclass(frozen=True)
class ChoiceRow:
    """One of a list of names, cycled."""

    label: str
    attr: str
    choices: Names
    shown: tuple[tuple[str, str], ...] = ()  # (name, what the player reads), where they differ

    def value(self, settings: Settings) -> str:
        name = str(getattr(settings, self.attr))
        return dict(self.shown).get(name, name)

    def adjust(self, settings: Settings, direction: int, big: bool) -> None:
        names = list(self.choices())
        current = getattr(settings, self.attr)
        if not names:
            return
        index = names.index(current) if current in names else (-1 if direction > 0 else 0)
        setattr(settings, self.attr, names[(index + direction) % len(names)])


@dataclass(frozen=True)
class ToggleRow:
    """On or off; Enter toggles it too."""

    label: str
    attr: str

    def value(self, settings: Settings) -> str:
        return "on" if getattr(settings, self.attr) else "off"

    def adjust(self, settings: Settings, direction: int, big: bool) -> None:
        setattr(settings, self.attr, not getattr(settings, self.attr))


@dataclass(frozen=True)
class SpeedRow:
    """One player's speed mod: Left/Right slower/faster (x by 0.25, C and M by 10 BPM; Shift: 1x, 100 BPM),
    Enter the next kind (x -> C -> M)."""

    player: int

    @property
    def label(self) -> str:
        return f"P{self.player + 1} speed"

    @property
    def attr(self) -> str:
        return SPEED_SETTINGS[self.player]

    def mod(self, settings: Settings) -> SpeedMod:
        return SpeedMod.parse(getattr(settings, self.attr))

    def value(self, settings: Settings) -> str:
        mod = self.mod(settings)
        kind = {"x": "XMod", "c": "CMod, constant", "m": "MMod, top BPM"}[mod.kind]
        return f"{mod} ({kind})"

    def adjust(self, settings: Settings, direction: int, big: bool) -> None:
        setattr(settings, self.attr, str(self.mod(settings).stepped(direction, big)))

    def next_kind(self, settings: Settings, direction: int = 1) -> None:
        setattr(settings, self.attr, str(self.mod(settings).next_kind(direction)))


@dataclass(frozen=True)
class ResolutionRow:
    """The window size, from a list of common ones (the current size stays in it)."""

    label: str = "Resolution"

    def value(self, settings: Settings) -> str:
        return f"{settings.width} x {settings.height}"

    def adjust(self, settings: Settings, direction: int, big: bool) -> None:
        sizes = sorted({*RESOLUTIONS, (settings.width, settings.height)})
        index = sizes.index((settings.width, settings.height))
        settings.width, settings.height = sizes[(index + direction) % len(sizes)]


@dataclass(frozen=True)
class BindingRow:
    """The key(s) of one player's panel; Enter waits for a key to bind."""

    player: int
    panel: int

    @property
    def label(self) -> str:
        return action_name((self.player, self.panel))

    def value(self, settings: Settings) -> str:
        bound = key_bindings(settings)
        names = sorted(key_name(k) for k, v in bound.keys.items() if v == (self.player, self.panel))
        names += sorted(c for c, v in bound.pads.items() if v == (self.player, self.panel))
        return ", ".join(names) if names else "(none)"

    def adjust(self, settings: Settings, direction: int, big: bool) -> None:
        """Left/Right do nothing here: a binding changes only by pressing the key."""


@dataclass(frozen=True)
class ActionRow:
    """Opens something (the sync calibration) with Enter."""

    label: str
    action: str

    def value(self, settings: Settings) -> str:
        return "Enter"

    def adjust(self, settings: Settings, direction: int, big: bool) -> None:
        """Left/Right do nothing here."""


Row = NumberRow | ChoiceRow | ToggleRow | SpeedRow | ResolutionRow | BindingRow | ActionRow


def action_name(action: tuple[int, int]) -> str:
    """ "P1 Left" for (0, 0)."""
    return f"P{action[0] + 1} {PANEL_NAMES[action[1]].capitalize()}"


def _as_stepmania(offset_ms: float) -> str:
    """The audio offset (+ = notes later) as StepMania's GlobalOffsetSeconds, which has the opposite sign
    (docs/RULES.md, rule 8)."""
    return f"StepMania GlobalOffset {stepmania_global_offset_s(offset_ms):+.3f} s"


def option_rows(stage_names: Names) -> list[Row]:
    """Every row, in screen order; ``stage_names`` lists the stages for the default stage."""
    return [
        NumberRow("Audio offset", "audio_offset_ms", 1.0, -2000.0, 2000.0, "{:+.0f} ms", _as_stepmania),
        ActionRow("Sync calibration", "calibrate"),
        NumberRow("Visual delay", "visual_delay_ms", 1.0, -2000.0, 2000.0, "{:+.0f} ms"),
        SpeedRow(0),
        SpeedRow(1),
        ChoiceRow("Judge", "judge_preset", lambda: tuple(JUDGE_PRESETS),
                  tuple((p.name, p.label) for p in JUDGE_PRESETS.values())),
        NumberRow("Judge scale", "judge_scale", 0.05, 0.25, 2.0, "{:.2f}"),
        ToggleRow("Fail at empty life", "fail_enabled"),
        ChoiceRow("Timing indicator", "timing_indicator", lambda: TIMING_INDICATORS,
                  (("off", "off"), ("on", "early/late and error bar"), ("ms", "with the offset in ms"))),
        ChoiceRow("Default stage", "default_stage", stage_names),
        ChoiceRow("Shadow quality", "shadow_quality", lambda: SHADOW_QUALITIES, SHADOW_LABELS),
        ToggleRow("Outlines", "outlines"),
        ToggleRow("Fullscreen", "fullscreen"),
        ResolutionRow(),
        NumberRow("Volume", "volume", 0.05, 0.0, 1.0, "{:.0%}"),
        ActionRow("Bind pad: P1", "bind_pad_1"),
        ActionRow("Bind pad: P2", "bind_pad_2"),
        *(BindingRow(p, i) for p in range(2) for i in range(len(PANEL_NAMES))),
    ]
