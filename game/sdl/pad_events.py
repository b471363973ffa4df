"""Pad input as the app hands it on: a control's change, and the menu key it stands for on menu screens."""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from game.input.keyboard import KeyBindings

CONTROL = "control"  # ControlEvent.type: never equal to one of pygame's (integer) event types
_PANEL_KEYS = (pygame.K_LEFT, pygame.K_DOWN, pygame.K_UP, pygame.K_RIGHT)
_MENU_KEYS = {"start": pygame.K_RETURN, "back": pygame.K_ESCAPE}


@dataclass(frozen=True)
class ControlEvent:
    """A pad control pressed or released; ``stamp``: when its event reached the game (perf_counter s)."""

    control: str
    pressed: bool
    stamp: float | None = None
    type: str = CONTROL


def menu_key_event(bindings: KeyBindings, event: ControlEvent) -> pygame.event.Event | None:
    """The key event a menu screen gets for a pad press: a bound panel is its arrow key, start is Enter and
    back is Escape (either player's); None for a release or an unbound control."""
    if not event.pressed:
        return None
    target = bindings.lookup(event.control)
    if target is not None:
        key = _PANEL_KEYS[target[1]]
    elif (menu := bindings.menu.get(event.control)) is not None:
        key = _MENU_KEYS[menu[1]]
    else:
        return None
    return pygame.event.Event(pygame.KEYDOWN, key=key, mod=0, unicode="", scancode=0, from_pad=True,
                              stamp=event.stamp)
