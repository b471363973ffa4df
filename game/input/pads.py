"""Dance pads and gamepads through SDL's joystick events: hot-plug, slots, names, and control changes.

SDL numbers a pad by an instance id that changes on every reconnection; the game gives each connected pad
the lowest free slot instead, so bindings saved as ``joy0:...`` keep working when the pad is plugged back.
A pad SDL recognises as a game controller (its controller database knows the pad by its GUID) comes with
its d-pad and start/back buttons bound for the player of its slot, unless that player bound a pad. Where the
pad's evdev node can be read (Linux), its buttons and hats come from there instead, with the kernel's
timestamps (``game.input.evdev_pads``), handed to ``on_control``; SDL's copies of them are ignored.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import pygame

from game.chart.notes import PANEL_NAMES
from game.input.controls import axis_changes, axis_state, button, hat_changes
from game.input.evdev_pads import EvdevDevice, EvdevPad
from game.names import printable

PAD_EVENTS = (pygame.JOYBUTTONDOWN, pygame.JOYBUTTONUP, pygame.JOYHATMOTION, pygame.JOYAXISMOTION)
DEVICE_EVENTS = (pygame.JOYDEVICEADDED, pygame.JOYDEVICEREMOVED)
# SDL game-controller mapping names -> the game's panels and menu buttons
_SDL_NAMES = {"dpleft": "left", "dpdown": "down", "dpup": "up", "dpright": "right", "start": "start",
              "back": "back"}
_HAT_BITS = {1: "up", 2: "right", 4: "down", 8: "left"}


class Joystick(Protocol):
    """What the registry needs of an opened pad (``pygame.joystick.Joystick`` is one)."""

    def get_instance_id(self) -> int: ...

    def get_name(self) -> str: ...

    def quit(self) -> None: ...


@dataclass
class Pad:
    """One connected pad and the state of its controls."""

    slot: int
    name: str
    joystick: Joystick
    mapping: dict[str, str] = field(default_factory=dict)  # SDL controller mapping: "dpleft" -> "h0.8", ...
    hats: dict[int, tuple[int, int]] = field(default_factory=dict)
    axes: dict[int, int] = field(default_factory=dict)
    held: set[str] = field(default_factory=set)
    evdev: EvdevPad | None = None  # the thread reading its buttons and hats from the kernel, if any
    evdev_path: str = ""

    @property
    def label(self) -> str:
        return f"pad {self.name!r} (joy{self.slot})"


def open_sdl_pad(device_index: int) -> tuple[Joystick, dict[str, str]]:
    """Open SDL's pad ``device_index``; with its controller mapping when SDL's database knows it."""
    joystick = pygame.joystick.Joystick(device_index)
    mapping: dict[str, str] = {}
    try:
        from pygame._sdl2 import controller

        if not controller.get_init():
            controller.init()
        if controller.is_controller(device_index):
            mapping = dict(controller.Controller(device_index).get_mapping())
    except (ImportError, pygame.error, AttributeError):
        mapping = {}
    return joystick, mapping


class PadRegistry:
    """The connected pads; turns SDL's joystick events into named control changes."""

    def __init__(self, open_pad: Callable[[int], tuple[Joystick, dict[str, str]]] = open_sdl_pad,
                 twin: Callable[[str, set[str]], EvdevDevice | None] | None = None) -> None:
        self.open_pad = open_pad
        self.twin = twin  # finds a pad's evdev node (``find_twin``); None: SDL's events only
        self.on_control: Callable[[str, bool, float], None] | None = None  # where an evdev thread's changes go
        self.pads: dict[int, Pad] = {}  # SDL instance id -> pad
        self.generation = 0  # counts connections and disconnections (what depends on the pads re-reads them)

    def connect(self, device_index: int) -> str:
        """Open pad ``device_index`` (a JOYDEVICEADDED); returns the line that tells the player."""
        try:
            joystick, mapping = self.open_pad(device_index)
            instance = joystick.get_instance_id()
            name = printable(joystick.get_name() or "unnamed pad")
        except (pygame.error, OSError) as exc:
            return f"a pad was connected but cannot be opened ({printable(exc)})"
        if instance in self.pads:
            return f"{self.pads[instance].label} is connected"
        used = {p.slot for p in self.pads.values()}
        slot = next(n for n in range(len(used) + 1) if n not in used)
        pad = self.pads[instance] = Pad(slot, name, joystick, mapping)
        self.generation += 1
        self._read_kernel(pad)
        how = (f"player {slot % 2 + 1} on its d-pad (SDL knows it)" if self.suggested(pad)[0]
               else "bind it in Options: Bind pad")
        kernel = ", kernel timestamps" if pad.evdev is not None else ""
        return f"{pad.label} connected{kernel}: {how}"

    def _read_kernel(self, pad: Pad) -> None:
        """Read ``pad``'s buttons and hats from its evdev node on a thread, when there is one to read."""
        if self.twin is None or self.on_control is None:
            return
        device = self.twin(pad.name, {p.evdev_path for p in self.pads.values() if p.evdev is not None})
        if device is None:
            return
        emit = self.on_control

        def held(control: str, pressed: bool, stamp: float) -> None:
            (pad.held.add if pressed else pad.held.discard)(control)
            emit(control, pressed, stamp)

        pad.evdev = EvdevPad(device, pad.slot, held)
        pad.evdev_path = getattr(device, "path", pad.name)
        pad.evdev.start()

    def disconnect(self, instance_id: int) -> tuple[str | None, list[str]]:
        """Forget a removed pad (a JOYDEVICEREMOVED): the line for the player and the controls it held."""
        pad = self.pads.pop(instance_id, None)
        if pad is None:
            return None, []
        self.generation += 1
        if pad.evdev is not None:
            pad.evdev.stop()
        with contextlib.suppress(pygame.error):
            pad.joystick.quit()
        return f"{pad.label} disconnected", sorted(pad.held)

    def changes(self, event: object) -> list[tuple[str, bool]]:
        """The (control, pressed) changes a pad event makes; [] for another event or an unknown pad."""
        pad = self.pads.get(getattr(event, "instance_id", None))
        if pad is None:
            return []
        kind = event.type
        if pad.evdev is not None and kind != pygame.JOYAXISMOTION:
            return []  # its buttons and hats come from the kernel, stamped there
        if kind in (pygame.JOYBUTTONDOWN, pygame.JOYBUTTONUP):
            changes = [(button(pad.slot, event.button), kind == pygame.JOYBUTTONDOWN)]
        elif kind == pygame.JOYHATMOTION:
            old = pad.hats.get(event.hat, (0, 0))
            pad.hats[event.hat] = tuple(event.value)
            changes = hat_changes(pad.slot, event.hat, old, tuple(event.value))
        elif kind == pygame.JOYAXISMOTION:
            old = pad.axes.get(event.axis, 0)
            new = pad.axes[event.axis] = axis_state(old, float(event.value))
            changes = axis_changes(pad.slot, event.axis, old, new)
        else:
            return []
        for control, pressed in changes:
            (pad.held.add if pressed else pad.held.discard)(control)
        return changes

    def suggested(self, pad: Pad) -> tuple[dict[str, tuple[int, int]], dict[str, tuple[int, str]]]:
        """Panel and menu bindings from SDL's controller mapping of ``pad``, for the player of its slot."""
        player = pad.slot % 2
        panels: dict[str, tuple[int, int]] = {}
        menu: dict[str, tuple[int, str]] = {}
        for sdl_name, action in _SDL_NAMES.items():
            control = _sdl_control(pad.slot, pad.mapping.get(sdl_name, ""))
            if control is None:
                continue
            if action in PANEL_NAMES:
                panels[control] = (player, PANEL_NAMES.index(action))
            else:
                menu[control] = (player, action)
        return panels, menu

    def suggested_bindings(self) -> tuple[dict[str, tuple[int, int]], dict[str, tuple[int, str]]]:
        """Every connected pad's suggested bindings."""
        panels: dict[str, tuple[int, int]] = {}
        menu: dict[str, tuple[int, str]] = {}
        for pad in sorted(self.pads.values(), key=lambda p: p.slot):
            more_panels, more_menu = self.suggested(pad)
            panels.update(more_panels)
            menu.update(more_menu)
        return panels, menu


def _sdl_control(slot: int, binding: str) -> str | None:
    """Our control name for one SDL mapping value ("b7", "h0.8", "+a1", "-a0"), or None."""
    try:
        if binding.startswith("b"):
            return button(slot, int(binding[1:]))
        if binding.startswith("h") and "." in binding:
            hat, bit = binding[1:].split(".")
            direction = _HAT_BITS.get(int(bit))
            return None if direction is None else f"joy{slot}:hat{int(hat)}:{direction}"
        if binding.lstrip("+-").startswith("a"):
            sign = "-" if binding.startswith("-") else "+"
            return f"joy{slot}:axis{int(binding.lstrip('+-')[1:].rstrip('~'))}:{sign}"
    except ValueError:
        return None
    return None
