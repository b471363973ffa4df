"""Shared look of the 2D screens: colours and a few drawing helpers over Batch2D."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from game.chart.pads import DANCE_SINGLE
from game.render.batch2d import PANEL_ROTATIONS, Shape, pack_instances
from game.screens.base import Frame

BACKGROUND = (0.04, 0.04, 0.09, 1.0)
TEXT = (0.95, 0.95, 1.0, 1.0)
DIM = (0.6, 0.62, 0.75, 1.0)
ACCENT = (1.0, 0.75, 0.2, 1.0)
WARN = (1.0, 0.45, 0.35, 1.0)
HIGHLIGHT = (0.25, 0.3, 0.6, 0.55)
PANEL_COLORS = ((0.95, 0.3, 0.75, 1.0), (0.3, 0.65, 1.0, 1.0), (0.3, 1.0, 0.55, 1.0), (1.0, 0.45, 0.3, 1.0))

_JUDGMENT_COLORS = {
    "W1": (0.6, 0.95, 1.0, 1.0), "W2": (1.0, 0.9, 0.3, 1.0), "W3": (0.4, 1.0, 0.4, 1.0),
    "W4": (0.3, 0.6, 1.0, 1.0), "W5": (0.8, 0.4, 1.0, 1.0), "Miss": (1.0, 0.25, 0.25, 1.0),
    "Held": (0.9, 0.9, 0.9, 1.0), "LetGo": (0.7, 0.3, 0.3, 1.0), "HitMine": (1.0, 0.5, 0.2, 1.0),
    "MissedHold": (0.7, 0.3, 0.3, 1.0),
}
_DIFFICULTY_COLORS = {
    "beginner": (0.4, 0.85, 1.0, 1.0), "easy": (0.4, 1.0, 0.5, 1.0), "medium": (1.0, 0.9, 0.35, 1.0),
    "hard": (1.0, 0.4, 0.4, 1.0), "challenge": (0.85, 0.45, 1.0, 1.0), "edit": (0.8, 0.8, 0.8, 1.0),
}
_GRADE_COLORS = {"AAAA": (0.6, 0.95, 1.0, 1.0), "AAA": (1.0, 0.9, 0.3, 1.0), "AA": (1.0, 0.9, 0.3, 1.0),
                 "A": (0.4, 1.0, 0.4, 1.0), "B": (0.3, 0.6, 1.0, 1.0), "C": (0.8, 0.4, 1.0, 1.0)}


def judgment_color(name: str) -> tuple[float, ...]:
    return _JUDGMENT_COLORS.get(name, TEXT)


def difficulty_color(name: str) -> tuple[float, ...]:
    return _DIFFICULTY_COLORS.get(name.lower(), TEXT)


def grade_color(grade: str) -> tuple[float, ...]:
    return _GRADE_COLORS.get(grade, WARN)


def clear(frame: Frame, color: tuple[float, ...]) -> None:
    """Clear the frame's colour and depth."""
    frame.ctx.clear(color)


def rect(frame: Frame, x: float, y: float, w: float, h: float, color: tuple[float, ...],
         radius: float = 4.0) -> None:
    """A filled rounded rectangle with its top-left corner at (x, y)."""
    frame.batch.draw(pack_instances([(x + w / 2, y + h / 2)], [(w, h)], 0.0, color, Shape.RECT, radius))


def dots(frame: Frame, xs: Sequence[float], y: float, size: float, color: tuple[float, ...]) -> None:
    """Round dots of ``size`` px centred at (x, y) for each x, in one draw."""
    if len(xs):
        frame.batch.draw(pack_instances(np.column_stack([xs, np.full(len(xs), y)]), (size, size), 0.0, color,
                                        Shape.RECT, size / 2))


def arrow_row(frame: Frame, cx: float, cy: float, size: float, spacing: float) -> None:
    """The four panel arrows side by side, each in its panel colour."""
    xs = [cx + column * spacing for column in DANCE_SINGLE.columns]
    frame.batch.draw(pack_instances([(x, cy) for x in xs], size, PANEL_ROTATIONS, PANEL_COLORS, Shape.ARROW,
                                    size * 0.06))
