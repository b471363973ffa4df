"""Options: bindings, sync, each player's speed mod, judge, stage and graphics, window and volume.

Changes apply to the shared settings at once (volume and the default stage take effect now, the rest at the
next play, the window at the next start) and are saved, only the differences and atomically, when the screen
is left.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import pygame

from game.audio.music import apply_volume
from game.config import bind_key, save_settings
from game.screens import ui
from game.screens.base import Frame
from game.screens.option_rows import (
    ActionRow,
    BindingRow,
    ResolutionRow,
    Row,
    SpeedRow,
    ToggleRow,
    action_name,
    option_rows,
)

if TYPE_CHECKING:
    from game.app import App
    from game.screens.stage_choice import StageChoice

VISIBLE_ROWS = 12


class OptionsScreen:
    """Up/Down picks a row, Left/Right (Shift: ten steps) changes it, Enter binds a key, opens, or turns a speed
    mod to the next kind; Esc saves."""

    def __init__(self, stages: StageChoice) -> None:
        self.stages = stages
        self.rows: list[Row] = option_rows(stages.names)
        self.app: App | None = None
        self.index = 0
        self.waiting = False  # the highlighted binding row waits for a key
        self.message = ""
        self._entered: dict | None = None

    def on_enter(self, app: App) -> None:
        self.app = app
        self._entered = dataclasses.asdict(app.settings)

    def on_exit(self) -> None:
        """Save what changed (a failure is one message; the settings stay in memory)."""
        app = self.app
        if app is None or self._entered == dataclasses.asdict(app.settings):
            return
        path = app.services.dirs.settings_file
        try:
            notices = save_settings(app.settings, path)
        except OSError as exc:
            app.notify(f"{path}: cannot save the settings ({exc.strerror or exc}); they last until you quit")
            return
        app.take_warnings(notices)
        self._entered = dataclasses.asdict(app.settings)

    @property
    def row(self) -> Row:
        return self.rows[self.index]

    def handle(self, event: object) -> None:
        if getattr(event, "type", None) != pygame.KEYDOWN or self.app is None:
            return
        if self.waiting:
            self._bind(event.key)
            return
        key, big = event.key, bool(getattr(event, "mod", 0) & pygame.KMOD_SHIFT)
        if key == pygame.K_ESCAPE:
            self.app.pop()
        elif key in (pygame.K_UP, pygame.K_DOWN):
            self.index = (self.index + (1 if key == pygame.K_DOWN else -1)) % len(self.rows)
            self.message = ""
        elif key in (pygame.K_LEFT, pygame.K_RIGHT):
            self._adjust(1 if key == pygame.K_RIGHT else -1, big)
        elif key in (pygame.K_RETURN, pygame.K_KP_ENTER, pygame.K_SPACE):
            self._activate()

    def _adjust(self, direction: int, big: bool) -> None:
        settings = self.app.settings
        self.row.adjust(settings, direction, big)
        self._apply_now()
        later = isinstance(self.row, ResolutionRow) or getattr(self.row, "attr", None) == "fullscreen"
        self.message = "applies at the next start" if later else ""

    def _apply_now(self) -> None:
        """The settings that take effect at once."""
        settings = self.app.settings
        apply_volume(self.app.music, settings.volume)
        self.stages.default = settings.default_stage

    def _activate(self) -> None:
        row = self.row
        if isinstance(row, BindingRow):
            self.waiting = True
            self.message = f"press a key for {row.label} (Esc cancels)"
        elif isinstance(row, ToggleRow):
            self._adjust(1, False)
        elif isinstance(row, SpeedRow):
            row.next_kind(self.app.settings)
        elif isinstance(row, ActionRow) and row.action == "calibrate":
            from game.screens.calibration import CalibrationScreen

            self.app.push(CalibrationScreen())
        elif isinstance(row, ActionRow) and row.action.startswith("bind_pad_"):
            from game.screens.pad_binding import PadBindingScreen

            self.app.push(PadBindingScreen(int(row.action[-1]) - 1))

    def _bind(self, key: int) -> None:
        """Bind ``key`` to the waiting row's panel; Escape cancels. A key taken elsewhere is swapped, and said."""
        self.waiting = False
        row = self.row
        if key == pygame.K_ESCAPE:
            self.message = "binding cancelled"
            return
        settings = self.app.settings
        try:
            settings.bindings, moved = bind_key(settings.bindings, row.player, row.panel, key)
        except ValueError as exc:  # a key pygame has no name for
            self.message = f"cannot bind that key: {exc}"
            return
        name = row.value(settings)
        self.message = f"{row.label} = {name}"
        if moved is not None:
            self.message += f"; {action_name(moved)} took its old key ({BindingRow(*moved).value(settings)})"

    def update(self, now: float) -> None:
        pass

    def draw(self, frame: Frame) -> None:
        ui.clear(frame, ui.BACKGROUND)
        w, h = frame.width, frame.height
        text, settings = frame.text, self.app.settings
        text.draw("Options", w * 0.05, h * 0.04, int(h * 0.06), ui.TEXT)
        first = max(0, min(self.index - VISIBLE_ROWS // 2, len(self.rows) - VISIBLE_ROWS))
        row_h = h * 0.062
        size = max(9, int(row_h * 0.62))
        for n, row in enumerate(self.rows[first:first + VISIBLE_ROWS]):
            i = first + n
            y = h * 0.13 + n * row_h
            if i == self.index:
                ui.rect(frame, w * 0.04, y - row_h * 0.08, w * 0.92, row_h * 0.95, ui.HIGHLIGHT)
            color = ui.PANEL_COLORS[row.panel] if isinstance(row, BindingRow) else ui.TEXT
            label = text.draw(row.label, w * 0.06, y, size, color, max_width=w * 0.4)
            waiting = self.waiting and i == self.index
            value = "press a key..." if waiting else row.value(settings)
            text.draw(value, w * 0.94, y, size, ui.ACCENT if waiting else ui.TEXT, anchor="topright",
                      max_width=w * 0.88 - label[2] - size)
        if self.message:
            text.draw(self.message, w / 2, h * 0.89, max(9, int(h * 0.032)), ui.ACCENT, anchor="center",
                      max_width=w * 0.92)
        text.draw("Up/Down choose   Left/Right change (Shift x10)   Enter bind/open   Esc save and back",
                  w / 2, h * 0.96, max(8, int(h * 0.026)), ui.DIM, anchor="center", max_width=w * 0.98)
