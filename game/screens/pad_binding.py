"""Binding a pad: "press each panel" learns one player's pad in four presses (then start and back, if wanted).

The screen takes pad input as controls (``takes_controls``), so a pad's presses are learned, not read as
menu keys. Each press of a control not yet used binds the action asked for and moves on; the four panels
are needed, start and back may be skipped with Enter. The learned controls replace the player's pad
controls (keys stay) when the last one is in; Escape leaves without changing anything. The options screen
saves the settings when it is left.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pygame

from game.chart.notes import PANEL_NAMES
from game.config import bind_pad
from game.screens import ui
from game.screens.base import Frame
from game.sdl.pad_events import CONTROL

if TYPE_CHECKING:
    from game.screens.base import ScreenHost

STEPS = (*PANEL_NAMES, "start", "back")
REQUIRED = len(PANEL_NAMES)  # start and back may be skipped


class PadBindingScreen:
    """Learns player ``player``'s pad: one press for each of :data:`STEPS`."""

    takes_controls = True

    def __init__(self, player: int) -> None:
        self.player = player
        self.learned: dict[str, str] = {}
        self.message = ""
        self.app: ScreenHost | None = None
        self.saved = False

    @property
    def step(self) -> str | None:
        """The action waiting for a press (None: all learned)."""
        return STEPS[len(self.learned)] if len(self.learned) < len(STEPS) else None

    def on_enter(self, app: ScreenHost) -> None:
        self.app = app
        if not app.services.pads.pads:
            self.message = "no pad connected: plug one in (it is found at once)"

    def on_exit(self) -> None:
        pass

    def handle(self, event: object) -> None:
        kind = getattr(event, "type", None)
        if kind == CONTROL:
            if event.pressed and self.step is not None:
                self._learn(event.control)
        elif kind == pygame.KEYDOWN:
            if event.key == pygame.K_ESCAPE:
                self.message = "pad binding cancelled"
                self.app.pop()
            elif event.key in (pygame.K_RETURN, pygame.K_KP_ENTER) and len(self.learned) >= REQUIRED:
                self._finish()

    def _learn(self, control: str) -> None:
        used = next((a for a, c in self.learned.items() if c == control), None)
        if used is not None:
            self.message = f"{control} is already {used}: press another"
            return
        self.learned[self.step] = control
        self.message = f"{list(self.learned)[-1]} = {control}"
        if self.step is None:
            self._finish()

    def _finish(self) -> None:
        settings = self.app.settings
        settings.bindings = bind_pad(settings.bindings, self.player, self.learned)
        self.saved = True
        self.app.notify(f"P{self.player + 1} pad bound: " + ", ".join(f"{a} {c}" for a, c in self.learned.items()))
        self.app.pop()

    def update(self, now: float) -> None:
        pass

    def draw(self, frame: Frame) -> None:
        ui.clear(frame, ui.BACKGROUND)
        w, h = frame.width, frame.height
        text = frame.text
        text.draw(f"Bind a pad: player {self.player + 1}", w * 0.05, h * 0.04, int(h * 0.06), ui.TEXT,
                  max_width=w * 0.9)
        size = max(10, int(h * 0.045))
        for n, action in enumerate(STEPS):
            y = h * 0.18 + n * h * 0.075
            waiting = action == self.step
            if waiting:
                ui.rect(frame, w * 0.2, y - h * 0.01, w * 0.6, h * 0.065, ui.HIGHLIGHT)
            color = ui.PANEL_COLORS[n] if n < len(PANEL_NAMES) else ui.TEXT
            optional = "" if n < REQUIRED else " (Enter skips)"
            text.draw(action.capitalize() + optional, w * 0.23, y, size, color, max_width=w * 0.3)
            shown = self.learned.get(action, "press it on the pad..." if waiting else "")
            text.draw(shown, w * 0.77, y, size, ui.ACCENT if waiting else ui.TEXT, anchor="topright",
                      max_width=w * 0.3)
        if self.message:
            text.draw(self.message, w / 2, h * 0.72, max(9, int(h * 0.034)), ui.ACCENT, anchor="center",
                      max_width=w * 0.92)
        text.draw("Press each panel on the pad   Enter: done after the four panels   Esc: cancel", w / 2, h * 0.95,
                  max(8, int(h * 0.026)), ui.DIM, anchor="center", max_width=w * 0.98)
