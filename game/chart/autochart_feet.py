"""The foot model of generated charts: two feet, alternating, each on one panel.

The left foot keeps to left/down/up and the right foot to right/down/up, so the body faces the
screen (no crossovers) unless a level allows them; a foot never steps where the other stands;
a holding foot stays put while the other does the steps. Higher levels allow candles (one foot
swinging down<->up past the other) and let a foot step twice on a fast stream's turn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from game.chart.pads import DANCE_SINGLE

__all__ = ["FeetRules", "FootModel", "LEFT", "DOWN", "UP", "RIGHT", "pick_jump", "pick_panel"]

LEFT, DOWN, UP, RIGHT = (DANCE_SINGLE.index(n) for n in ("left", "down", "up", "right"))
JUMPS = ((LEFT, RIGHT), (LEFT, UP), (DOWN, RIGHT), (LEFT, DOWN), (UP, RIGHT))  # (left foot, right foot)


def pick_panel(rng: np.random.Generator, weights: dict[int, float]) -> int:
    """A panel drawn with probability proportional to its weight (panels of weight 0 never)."""
    panels = [p for p, w in sorted(weights.items()) if w > 0]
    p = np.array([weights[q] for q in panels])
    return int(rng.choice(panels, p=p / p.sum()))


def pick_jump(rng: np.random.Generator) -> tuple[int, int]:
    """The (left, right) panels of a jump that keeps the body facing the screen."""
    return JUMPS[int(rng.integers(len(JUMPS)))]


@dataclass(frozen=True)
class FeetRules:
    """What a level allows: crossover and candle weights (0: never)."""

    crossover: float = 0.0
    candle: float = 0.0


class FootModel:
    """Where each foot stands; picks the panel of the next step."""

    def __init__(self, rules: FeetRules, rng: np.random.Generator) -> None:
        self.rules = rules
        self.rng = rng
        self.on = [-1, -1]  # panel under the left (0) and right (1) foot; -1: not yet on the pad
        self.last = 1  # the first step is the left foot's
        self.held: int | None = None  # the foot holding a panel down

    def step(self) -> tuple[int, int]:
        """``(foot, panel)`` of the next step: the foot that did not step last (the free one during a hold)."""
        foot = 1 - self.last if self.held is None else 1 - self.held
        home, cross = (LEFT, RIGHT) if foot == 0 else (RIGHT, LEFT)
        weights = {home: 2.0, DOWN: 1.0, UP: 1.0, cross: self.rules.crossover}
        here = self.on[foot]
        if here in (DOWN, UP):  # a candle: the same foot from down to up or back, past the other foot
            swing = UP if here == DOWN else DOWN
            weights[swing] = self.rules.candle if self.on[1 - foot] in (home, cross) else weights[swing]
        if here in weights:
            weights[here] *= 0.3  # prefer moving to stamping on one panel
        weights.pop(self.on[1 - foot], None)
        panel = pick_panel(self.rng, weights)
        self.on[foot] = panel
        self.last = foot
        return foot, panel

    def jump(self) -> tuple[int, int]:
        """Both feet land: ``(left panel, right panel)``."""
        left, right = pick_jump(self.rng)
        self.on = [left, right]
        self.last = 1
        return left, right
