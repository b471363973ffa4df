"""Results: judgment counts, score, grade, max combo and timing statistics per player."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pygame

from game.screens import ui
from game.screens.base import Frame

if TYPE_CHECKING:
    from game.app import App

ROWS = (("W1", "Marvelous"), ("W2", "Perfect"), ("W3", "Great"), ("W4", "Good"), ("W5", "Boo"),
        ("Miss", "Miss"), ("HoldOK", "OK"), ("HoldNG", "NG"), ("MinesHit", "Mines hit"))


class ResultsScreen:
    """Shows each player's report; Enter or Escape returns to song select."""

    def __init__(self, title: str, difficulty: str, reports: list[dict]) -> None:
        self.title = title
        self.difficulty = difficulty
        self.reports = reports
        self.app: App | None = None

    def on_enter(self, app: App) -> None:
        self.app = app

    def on_exit(self) -> None:
        pass

    def handle(self, event: object) -> None:
        if getattr(event, "type", None) == pygame.KEYDOWN and self.app is not None and event.key in (
            pygame.K_RETURN, pygame.K_KP_ENTER, pygame.K_ESCAPE
        ):
            self.app.pop()

    def update(self, now: float) -> None:
        pass

    def draw(self, frame: Frame) -> None:
        ui.clear(frame, ui.BACKGROUND)
        w, h = frame.width, frame.height
        text = frame.text
        text.draw(f"{self.title}  ({self.difficulty})", w / 2, h * 0.06, int(h * 0.05), ui.TEXT, anchor="center")
        columns = len(self.reports)
        for i, report in enumerate(self.reports):
            cx = w * (i + 0.5) / columns
            grade = "FAILED" if report["failed"] else report["grade"]
            text.draw(grade, cx, h * 0.2, int(h * 0.12), ui.grade_color(grade), anchor="center")
            text.draw(f"{report['score_percent']:.2f} %", cx, h * 0.31, int(h * 0.06), ui.TEXT, anchor="center")
            y = h * 0.40
            for key, label in ROWS:
                text.draw(label, cx - w * 0.12, y, int(h * 0.035), ui.judgment_color(key), anchor="midleft")
                text.draw(str(report["judgments"][key]), cx + w * 0.12, y, int(h * 0.035), ui.TEXT,
                          anchor="midright")
                y += h * 0.045
            stats = report["timing_error_ms"]
            text.draw(f"max combo {report['max_combo']}", cx, y + h * 0.02, int(h * 0.035), ui.TEXT,
                      anchor="center")
            text.draw(f"timing {stats['mean']:+.1f} ms, sd {stats['std']:.1f} ms", cx, y + h * 0.07,
                      int(h * 0.03), ui.DIM, anchor="center")
        text.draw("Enter continues", w / 2, h * 0.95, int(h * 0.03), ui.DIM, anchor="center")
