"""Pad controls by name, the changes a pad's raw state makes to them, and debouncing.

A pad control is named ``joy<N>:button<B>``, ``joy<N>:hat<H>:<left|right|up|down>`` or
``joy<N>:axis<A>:<+|->``: ``N`` is the pad's slot (the order pads were connected in, the lowest free
number first, so a pad unplugged and plugged back keeps its slot). Plain Python: no pygame.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Hashable
from dataclasses import dataclass

HAT_DIRECTIONS = ("left", "right", "up", "down")
AXIS_ON = 0.5  # an axis past this (of its full range) presses its direction ...
AXIS_OFF = 0.3  # ... and goes back under this to release it (hysteresis: no chatter at the threshold)
DEBOUNCE_S = 0.020  # StepMania's InputDebounceTime

_PATTERN = re.compile(r"joy(\d{1,2}):(?:button(\d{1,3})|hat(\d{1,2}):(left|right|up|down)|axis(\d{1,2}):([+-]))")


class ControlError(ValueError):
    """A pad control name that does not parse."""


@dataclass(frozen=True)
class PadControl:
    """One named control of one pad slot."""

    slot: int
    kind: str  # "button", "hat" or "axis"
    index: int
    direction: str = ""  # a hat's left/right/up/down, an axis's + or -

    @property
    def name(self) -> str:
        where = f"joy{self.slot}:{self.kind}{self.index}"
        return f"{where}:{self.direction}" if self.direction else where


def parse_control(text: str) -> PadControl:
    """The control named ``text`` ("joy0:button3", "joy1:hat0:up", "joy0:axis1:-")."""
    match = _PATTERN.fullmatch(text.strip().lower())
    if match is None:
        raise ControlError(f"{text!r} is not a pad control (e.g. 'joy0:button3', 'joy0:hat0:left', "
                           f"'joy0:axis1:+')")
    slot, button, hat, hat_dir, axis, sign = match.groups()
    if button is not None:
        return PadControl(int(slot), "button", int(button))
    if hat is not None:
        return PadControl(int(slot), "hat", int(hat), hat_dir)
    return PadControl(int(slot), "axis", int(axis), sign)


def button(slot: int, index: int) -> str:
    return PadControl(slot, "button", index).name


def hat_changes(slot: int, hat: int, old: tuple[int, int], new: tuple[int, int]) -> list[tuple[str, bool]]:
    """The (control, pressed) changes of a hat moving from ``old`` to ``new`` (x: -1 left, +1 right; y: +1 up,
    -1 down), releases first."""
    def held(value: tuple[int, int]) -> set[str]:
        x, y = value
        return {d for d, on in zip(HAT_DIRECTIONS, (x < 0, x > 0, y > 0, y < 0), strict=True) if on}

    before, after = held(old), held(new)
    names = [PadControl(slot, "hat", hat, d).name for d in HAT_DIRECTIONS]
    released = [(n, False) for d, n in zip(HAT_DIRECTIONS, names, strict=True) if d in before - after]
    pressed = [(n, True) for d, n in zip(HAT_DIRECTIONS, names, strict=True) if d in after - before]
    return released + pressed


def axis_state(old: int, value: float) -> int:
    """An axis's pressed direction (-1, 0, +1) after reading ``value`` in [-1, 1], with hysteresis."""
    if not math.isfinite(value):
        return old
    if old and value * old > AXIS_OFF:
        return old
    if value >= AXIS_ON:
        return 1
    if value <= -AXIS_ON:
        return -1
    return 0


def axis_changes(slot: int, axis: int, old: int, new: int) -> list[tuple[str, bool]]:
    """The (control, pressed) changes of an axis going from direction ``old`` to ``new``."""
    changes: list[tuple[str, bool]] = []
    if old and old != new:
        changes.append((PadControl(slot, "axis", axis, "+" if old > 0 else "-").name, False))
    if new and old != new:
        changes.append((PadControl(slot, "axis", axis, "+" if new > 0 else "-").name, True))
    return changes


class Debouncer:
    """StepMania's input debounce: a control's change is passed on at once when the last one passed on is at
    least ``debounce_s`` old; one that comes sooner waits until then and is dropped if the control has gone
    back meanwhile (a bounce). A passed change keeps the time of the change itself, so a press is judged when
    it first happened.

    ``emit(control, pressed, t)`` receives the changes; call :meth:`flush` with the current time so a waiting
    change is not held past its due time.
    """

    def __init__(self, emit: Callable[[Hashable, bool, float], object], debounce_s: float = DEBOUNCE_S) -> None:
        self.emit = emit
        self.debounce_s = debounce_s
        self._reported: dict[Hashable, tuple[bool, float]] = {}  # control -> (state passed on, when)
        self._waiting: dict[Hashable, tuple[bool, float]] = {}  # control -> (state, time of the change)

    def feed(self, control: Hashable, pressed: bool, t: float) -> None:
        """Take one raw change of ``control`` at ``t``."""
        self._flush_one(control, t)
        state, when = self._reported.get(control, (False, -math.inf))
        if pressed == state:
            self._waiting.pop(control, None)  # back where it was: the change in between was a bounce
        elif t - when >= self.debounce_s:
            self._pass(control, pressed, t, t)
        else:
            self._waiting[control] = (pressed, t)

    def flush(self, now: float) -> None:
        """Pass on every waiting change whose debounce time has gone by at ``now``."""
        for control in list(self._waiting):
            self._flush_one(control, now)

    def _flush_one(self, control: Hashable, now: float) -> None:
        waiting = self._waiting.get(control)
        if waiting is None:
            return
        due = self._reported[control][1] + self.debounce_s
        if now >= due:
            del self._waiting[control]
            self._pass(control, waiting[0], waiting[1], due)

    def _pass(self, control: Hashable, pressed: bool, t: float, reported_at: float) -> None:
        self._reported[control] = (pressed, reported_at)
        self.emit(control, pressed, t)
