"""Pads read straight from Linux's evdev, stamped with the kernel's time of each event (python-evdev).

SDL reads a pad on the main thread when the game pumps its events, so a press waits for that; the kernel
stamps each event when the device reports it. Where the pad's ``/dev/input/event*`` node is readable, a
thread of its own reads it and hands each button or hat change on with the kernel's stamp (mapped onto
``time.perf_counter``, the timebase of the song clocks' ``at``); SDL's copies of those events are then
ignored (``game.input.pads``). Buttons and hats are numbered as SDL's Linux driver numbers them, so a
binding made through SDL ("joy0:button3") means the same button here. Anywhere else (no evdev, no access,
another OS) SDL's events are used.
"""

from __future__ import annotations

import select
import threading
import time
from collections.abc import Callable, Iterable
from typing import Protocol

from game.input.controls import button, hat_changes

EV_SYN, EV_KEY, EV_ABS = 0, 1, 3
BTN_JOYSTICK = 0x120
KEY_MAX = 0x2FF
ABS_HAT0X, ABS_HAT3Y = 0x10, 0x17

Emit = Callable[[str, bool, float], None]  # (control, pressed, perf_counter stamp)


class EvdevDevice(Protocol):
    """What the reader needs of ``evdev.InputDevice``."""

    name: str

    def capabilities(self) -> dict[int, list]: ...

    def fileno(self) -> int: ...

    def read(self) -> Iterable: ...

    def close(self) -> None: ...


def button_numbers(key_codes: Iterable[int]) -> dict[int, int]:
    """Kernel key code -> SDL's button number: codes from BTN_JOYSTICK up first, then those below it."""
    codes = sorted(set(key_codes))
    ordered = [c for c in codes if BTN_JOYSTICK <= c < KEY_MAX] + [c for c in codes if c < BTN_JOYSTICK]
    return {code: n for n, code in enumerate(ordered)}


def hat_numbers(abs_codes: Iterable[int]) -> dict[int, int]:
    """ABS_HATnX/Y code -> SDL's hat number (hats counted in order of those present)."""
    pairs = sorted({(c - ABS_HAT0X) // 2 for c in abs_codes if ABS_HAT0X <= c <= ABS_HAT3Y})
    index = {pair: n for n, pair in enumerate(pairs)}
    return {c: index[(c - ABS_HAT0X) // 2] for c in abs_codes if ABS_HAT0X <= c <= ABS_HAT3Y}


class EvdevPad(threading.Thread):
    """Reads one pad's evdev node and emits its button and hat changes for pad slot ``slot``."""

    def __init__(self, device: EvdevDevice, slot: int, emit: Emit) -> None:
        super().__init__(name=f"evdev-pad-{slot}", daemon=True)
        self.device, self.slot, self.emit = device, slot, emit
        caps = device.capabilities()
        self.buttons = button_numbers(caps.get(EV_KEY, []))
        abs_codes = [c[0] if isinstance(c, tuple) else c for c in caps.get(EV_ABS, [])]
        self.hats = hat_numbers(abs_codes)
        self._hat_state: dict[int, tuple[int, int]] = {}
        self._stop = threading.Event()
        self._offset = time.perf_counter() - time.time()  # kernel (CLOCK_REALTIME) -> perf_counter

    def stop(self) -> None:
        self._stop.set()

    def run(self) -> None:
        from game.threads import raise_priority

        raise_priority()
        try:
            while not self._stop.is_set():
                ready, _, _ = select.select([self.device.fileno()], [], [], 0.05)
                if ready:
                    for event in self.device.read():
                        self.handle(event.type, event.code, event.value, event.timestamp())
        except OSError:  # unplugged: SDL's JOYDEVICEREMOVED tells the game
            return
        finally:
            self.device.close()

    def handle(self, kind: int, code: int, value: int, kernel_s: float) -> None:
        """One kernel event (type, code, value at ``kernel_s`` of CLOCK_REALTIME)."""
        stamp = kernel_s + self._offset
        if kind == EV_KEY and code in self.buttons and value in (0, 1):
            self.emit(button(self.slot, self.buttons[code]), value == 1, stamp)
        elif kind == EV_ABS and code in self.hats:
            hat = self.hats[code]
            x, y = self._hat_state.get(hat, (0, 0))
            step = (value > 0) - (value < 0)
            # evdev's hat Y is +1 down; SDL's (and the game's) is +1 up
            new = (step, y) if (code - ABS_HAT0X) % 2 == 0 else (x, -step)
            self._hat_state[hat] = new
            for control, pressed in hat_changes(self.slot, hat, (x, y), new):
                self.emit(control, pressed, stamp)


def find_twin(name: str, taken: set[str]) -> EvdevDevice | None:
    """The readable evdev node of the pad SDL calls ``name`` (not one already read), or None where there is
    no evdev (not Linux, python-evdev missing, no access to /dev/input)."""
    try:
        import evdev
    except ImportError:
        return None
    try:
        paths = evdev.list_devices()
    except OSError:
        return None
    for path in paths:
        if path in taken:
            continue
        try:
            device = evdev.InputDevice(path)
        except OSError:
            continue
        if device.name == name and EV_KEY in device.capabilities():
            return device
        device.close()
    return None
