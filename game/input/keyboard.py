"""Key and pad bindings: a control -> (player, panel) table, and a source fed with control changes.

Key names are pygame's ``K_*`` constant names without the prefix, in lower case
("left", "kp4", "a", "return"). They come from ``pygame.constants`` and so need
no display, unlike ``pygame.key.name``, which fails before the video system is up.
A pad control is named as in ``game.input.controls`` ("joy0:button3", "joy0:hat0:left"); a panel may
have keys and pad controls at once, and a pad control may also be a player's menu ``start`` or ``back``.
"""

from __future__ import annotations

import functools
import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field

from game.chart.notes import PANEL_NAMES, PANELS
from game.input.controls import ControlError, parse_control
from game.input.events import PanelEvent

PLAYERS = 2

# Defaults by constant name: player 1 on the arrow keys, player 2 on the numeric keypad.
_DEFAULT_NAMES = (("left", "down", "up", "right"), ("kp4", "kp2", "kp8", "kp6"))
MENU_BUTTONS = ("start", "back")  # a player's menu buttons: pad controls only (the keyboard has Enter/Escape)

Control = int | str  # a pygame key code, or a pad control name


class BindingError(ValueError):
    """A key binding table that cannot be used (unknown key, player or panel; a key bound twice)."""


@functools.cache  # pygame's constants never change: the tables are made once (read-only by contract)
def _key_codes() -> dict[str, int]:
    """Every accepted key name (all pygame aliases, lower case) -> key code."""
    import pygame.constants as pc  # lazy: keeps pygame (and its banner) out of plain imports

    return {n[2:].lower(): getattr(pc, n) for n in dir(pc) if n.startswith("K_") and n != "K_UNKNOWN"}


@functools.cache
def _canonical_names() -> dict[int, str]:
    """Key code -> one stable name: the shortest alias, then the first alphabetically."""
    codes = _key_codes()
    names: dict[int, str] = {}
    for name in sorted(codes, key=lambda s: (len(s), s)):
        names.setdefault(codes[name], name)
    return names


def key_code(name: str) -> int:
    """The pygame key code for a key name such as "left" or "kp4" (case-insensitive)."""
    codes = _key_codes()
    try:
        return codes[name.strip().lower()]
    except KeyError:
        raise BindingError(f"unknown key name {name!r}") from None


def key_name(code: int) -> str:
    """The canonical name of a pygame key code (inverse of :func:`key_code`)."""
    try:
        return _canonical_names()[code]
    except KeyError:
        raise BindingError(f"unknown key code {code}") from None


@dataclass(frozen=True)
class KeyBindings:
    """Which control presses which panel: ``keys`` maps a pygame key code, ``pads`` a pad control name, to
    ``(player, panel)``; ``menu`` maps a pad control to ``(player, "start" | "back")``."""

    keys: Mapping[int, tuple[int, int]]
    pads: Mapping[str, tuple[int, int]] = field(default_factory=dict)
    menu: Mapping[str, tuple[int, str]] = field(default_factory=dict)

    @staticmethod
    def default() -> KeyBindings:
        """Player 1 on the arrow keys, player 2 on keypad 4/2/8/6, no pad."""
        return KeyBindings.from_dict({})

    def lookup(self, control: Control) -> tuple[int, int] | None:
        """The ``(player, panel)`` a key code or pad control is bound to, or None."""
        if isinstance(control, str):
            return self.pads.get(control)
        return self.keys.get(control)

    def with_pads(self, extra: Mapping[str, tuple[int, int]], menu: Mapping[str, tuple[int, str]]) -> KeyBindings:
        """These bindings plus pad controls of a recognised pad, for panels and buttons that have no pad control."""
        bound = set(self.pads.values())
        pads = dict(self.pads)
        pads.update({c: t for c, t in extra.items() if t not in bound and c not in pads})
        has_menu = set(self.menu.values())
        full_menu = dict(self.menu)
        full_menu.update({c: t for c, t in menu.items() if t not in has_menu and c not in pads and c not in full_menu})
        return KeyBindings(self.keys, pads, full_menu)

    def to_dict(self) -> dict[str, dict[str, str | list[str]]]:
        """A plain dict for TOML: ``{"p1": {"left": "left", ...}, "p2": {...}}``.

        A panel with one control maps to its name, with several to a list, with none to ``[]``; a menu button
        appears only when bound.
        """
        names = _canonical_names()
        table: dict[str, dict[str, str | list[str]]] = {}
        for player in range(PLAYERS):
            row: dict[str, str | list[str]] = {}
            for panel, panel_name in enumerate(PANEL_NAMES):
                bound = sorted(names[k] for k, v in self.keys.items() if v == (player, panel))
                bound += sorted(c for c, v in self.pads.items() if v == (player, panel))
                row[panel_name] = bound[0] if len(bound) == 1 else bound
            for button in MENU_BUTTONS:
                bound = sorted(c for c, v in self.menu.items() if v == (player, button))
                if bound:
                    row[button] = bound[0] if len(bound) == 1 else bound
            table[f"p{player + 1}"] = row
        return table

    @staticmethod
    def from_dict(data: Mapping[str, object]) -> KeyBindings:
        """Build from a :meth:`to_dict`-shaped dict; panels it leaves out keep their default keys.

        A value is a control name or a list of names (``[]`` unbinds the panel).
        Raises :class:`BindingError` naming the bad entry.
        """
        wanted: dict[tuple[int, int | str], list[str]] = {
            (p, i): [_DEFAULT_NAMES[p][i]] for p in range(PLAYERS) for i in range(PANELS)
        }
        for player_key, row in data.items():
            player = _parse_player(player_key)
            if not isinstance(row, Mapping):
                raise BindingError(f"bindings.{player_key} must be a table of panel = key name(s)")
            for panel_key, value in row.items():
                if panel_key in MENU_BUTTONS:
                    wanted[(player, panel_key)] = _parse_names(value, f"{player_key}.{panel_key}")
                    continue
                if panel_key not in PANEL_NAMES:
                    raise BindingError(f"bindings.{player_key}: unknown panel {panel_key!r}")
                wanted[(player, PANEL_NAMES.index(panel_key))] = _parse_names(value, f"{player_key}.{panel_key}")
        return _build(wanted)


def _build(wanted: Mapping[tuple[int, int | str], list[str]]) -> KeyBindings:
    """The table from each action's control names; a control bound to two actions is an error."""
    codes = _key_codes()
    keys: dict[int, tuple[int, int]] = {}
    pads: dict[str, tuple[int, int]] = {}
    menu: dict[str, tuple[int, str]] = {}
    where: dict[Control, str] = {}
    for (player, action), names in wanted.items():
        here = f"p{player + 1}.{action if isinstance(action, str) else PANEL_NAMES[action]}"
        for name in names:
            control = _control(name, here, codes, menu_button=isinstance(action, str))
            if control in where and where[control] != here:
                what = "pad control" if isinstance(control, str) else "key"
                raise BindingError(f"{what} {name!r} is bound to both {where[control]} and {here}")
            where[control] = here
            if isinstance(action, str):
                menu[control] = (player, action)
            elif isinstance(control, str):
                pads[control] = (player, action)
            else:
                keys[control] = (player, action)
    return KeyBindings(keys, pads, menu)


def _control(name: str, here: str, codes: Mapping[str, int], menu_button: bool) -> Control:
    """A key code, or a pad control's canonical name, for ``name`` bound at ``here``."""
    text = name.strip().lower()
    if ":" in text:
        try:
            return parse_control(text).name
        except ControlError as exc:
            raise BindingError(f"bindings.{here}: {exc}") from None
    if menu_button:
        raise BindingError(f"bindings.{here}: {name!r} is not a pad control (menu buttons are pad controls, "
                           f"such as 'joy0:button9'; the keyboard's are Enter and Escape)")
    code = codes.get(text)
    if code is None:
        raise BindingError(f"bindings.{here}: unknown key name {name!r}")
    return code


def _parse_player(name: str) -> int:
    """The player index of a table key: "p1" -> 0, "p2" -> 1."""
    if name in ("p1", "p2"):
        return int(name[1]) - 1
    raise BindingError(f"bindings: unknown player {name!r} (expected 'p1' or 'p2')")


def _parse_names(value: object, where: str) -> list[str]:
    """A key name or a list of key names."""
    if isinstance(value, str):
        return [value]
    if isinstance(value, list | tuple) and all(isinstance(v, str) for v in value):
        return list(value)
    raise BindingError(f"bindings.{where} must be a key name or pad control, or a list of them, not {value!r}")


class KeyboardSource:
    """Panel events from key and pad presses that the app feeds in, stamped with song time.

    A panel goes down when its first bound control goes down and up when its last
    one is released, so key repeat (and a second key or pad on the same panel) never
    makes a second press. Times are clamped to be non-decreasing.
    """

    def __init__(self, bindings: KeyBindings | None = None) -> None:
        self.bindings = bindings if bindings is not None else KeyBindings.default()
        self._held_keys: dict[tuple[int, int], set[Control]] = {}
        self._pending: deque[PanelEvent] = deque()
        self._last_t = -math.inf

    def feed(self, key: Control, pressed: bool, t: float) -> bool:
        """Take one press (``pressed``) or release of a key or pad control at song time ``t``; True if bound."""
        target = self.bindings.lookup(key)
        if target is None:
            return False
        held = self._held_keys.setdefault(target, set())
        was_down = bool(held)
        if pressed:
            held.add(key)
        else:
            held.discard(key)
        if bool(held) != was_down:
            self._emit(target, bool(held), t)
        return True

    def flush(self, now: float) -> None:
        """Nothing waits here (a ``KeyFeeder``; a debouncer in front of this source holds changes back)."""

    def release_all(self, t: float) -> None:
        """Release every held panel at ``t`` (e.g. when the window loses focus and KEYUPs get lost)."""
        for target, held in sorted(self._held_keys.items()):
            if held:
                held.clear()
                self._emit(target, False, t)

    def is_down(self, player: int, panel: int) -> bool:
        """Whether a panel is currently held (including events not yet polled)."""
        return bool(self._held_keys.get((player, panel)))

    def poll(self, now: float) -> list[PanelEvent]:
        """Every fed event with ``t <= now`` not returned before, in time order."""
        out: list[PanelEvent] = []
        while self._pending and self._pending[0].t <= now:
            out.append(self._pending.popleft())
        return out

    def _emit(self, target: tuple[int, int], pressed: bool, t: float) -> None:
        self._last_t = t = max(float(t), self._last_t)
        self._pending.append(PanelEvent(target[0], target[1], pressed, t))
