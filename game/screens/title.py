"""Title screen: the game's name and what to press."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import pygame

from game.screens import ui
from game.screens.base import Frame
from game.screens.song_scan import draw_scan

if TYPE_CHECKING:
    from game.app import App
    from game.screens.stage_choice import StageChoice


class TitleScreen:
    """Enter opens song select, O the options, Escape quits."""

    def __init__(self, stages: StageChoice) -> None:
        self.stages = stages
        self.app: App | None = None
        self.t = 0.0

    def on_enter(self, app: App) -> None:
        self.app = app

    def on_exit(self) -> None:
        pass

    def handle(self, event: object) -> None:
        if getattr(event, "type", None) != pygame.KEYDOWN or self.app is None:
            return
        if event.key in (pygame.K_RETURN, pygame.K_KP_ENTER, pygame.K_SPACE):
            from game.screens.song_select import SongSelectScreen

            self.app.push(SongSelectScreen(self.stages))
        elif event.key == pygame.K_o:
            from game.screens.options import OptionsScreen

            self.app.push(OptionsScreen(self.stages))
        elif event.key == pygame.K_ESCAPE:
            self.app.pop()

    def update(self, now: float) -> None:
        self.t = now

    def draw(self, frame: Frame) -> None:
        ui.clear(frame, ui.BACKGROUND)
        w, h = frame.width, frame.height
        # Four arrows bouncing on the beat of an imaginary 120 BPM song.
        bounce = abs(math.sin(self.t * math.pi * 2.0)) * 0.08
        size = h * (0.12 + bounce * 0.2)
        ui.arrow_row(frame, w / 2, h * 0.30, size, spacing=size * 1.15)
        frame.text.draw("CAM2DANCE", w / 2, h * 0.52, int(h * 0.11), ui.TEXT, anchor="center")
        frame.text.draw("an open-source dance game", w / 2, h * 0.62, int(h * 0.04), ui.DIM, anchor="center")
        if int(self.t * 2) % 2 == 0:
            frame.text.draw("Press Enter", w / 2, h * 0.78, int(h * 0.05), ui.TEXT, anchor="center")
        frame.text.draw("O options   Esc quits", w / 2, h * 0.92, int(h * 0.03), ui.DIM, anchor="center")
        if self.app is not None:
            draw_scan(frame, self.app.services, w * 0.2, h * 0.84, w * 0.6)
