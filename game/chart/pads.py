"""Pad layouts: the panels of one game type, their names, track columns, arrow rotations and mat positions.

One row per game type, as pydance's game-type table has it: the track, the dancer's mat, the key bindings,
the judge and the replay format read the panel count and names from here, never from a literal 4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["DANCE_SINGLE", "PAD_LAYOUTS", "PadLayout", "Panel"]


@dataclass(frozen=True)
class Panel:
    """One panel: its name, where its arrows scroll and how they point, and where it lies on the mat."""

    name: str
    column: float  # track column, in column widths from the lane's centre (left of centre is negative)
    rotation: float  # radians, clockwise on screen (y down), turning a left-pointing arrow to this panel
    mat_xz: tuple[float, float]  # centre on the mat in squares (dancer frame: +x is the dancer's left, +z front)


@dataclass(frozen=True)
class PadLayout:
    """The panels of one game type, in the order notes number them."""

    name: str  # the StepMania stepstype
    panels: tuple[Panel, ...]

    @property
    def count(self) -> int:
        return len(self.panels)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.panels)

    @property
    def columns(self) -> np.ndarray:
        return np.array([p.column for p in self.panels], np.float64)

    @property
    def rotations(self) -> tuple[float, ...]:
        return tuple(p.rotation for p in self.panels)

    @property
    def mat_xz(self) -> np.ndarray:
        """(count, 2) panel centres on the mat, in squares."""
        return np.array([p.mat_xz for p in self.panels], np.float64)

    def index(self, name: str) -> int:
        """The number of the panel called ``name``; ValueError naming the panels otherwise."""
        try:
            return self.names.index(name)
        except ValueError:
            raise ValueError(f"{self.name} has no panel {name!r}; panels: {', '.join(self.names)}") from None


DANCE_SINGLE = PadLayout("dance-single", (
    Panel("left", -1.5, 0.0, (1.0, 0.0)),
    Panel("down", -0.5, -0.5 * math.pi, (0.0, -1.0)),
    Panel("up", 0.5, 0.5 * math.pi, (0.0, 1.0)),
    Panel("right", 1.5, math.pi, (-1.0, 0.0)),
))
PAD_LAYOUTS = {layout.name: layout for layout in (DANCE_SINGLE,)}
