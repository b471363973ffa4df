"""Judgments and timing windows (StepMania, ITG and FA+ presets, scaled by judge difficulty).

Window edges are inclusive: an error exactly equal to a window's half-width earns
that window. ``EDGE_TOLERANCE`` absorbs float64 rounding in ``t - note_time`` so a
press computed as ``note_time + window`` still lands on the inclusive edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

EDGE_TOLERANCE = 1e-9  # seconds; far below any timing a player or a clock can produce

# StepMania's judge-difficulty levels ("Judge 1".."Judge 8") as TimingWindowScale values.
_JUDGE_SCALES = (1.50, 1.33, 1.16, 1.00, 0.84, 0.66, 0.50, 0.33)


class Judgment(IntEnum):
    """One judgment. Values are stored in int8 result arrays (0 means "none yet")."""

    W1 = 1
    W2 = 2
    W3 = 3
    W4 = 4
    W5 = 5
    MISS = 6
    HOLD_OK = 7  # StepMania's Held
    HOLD_NG = 8  # StepMania's LetGo
    MINE_HIT = 9  # StepMania's HitMine
    HOLD_MISSED = 10  # StepMania's MissedHold: the head was missed; no life, no points, judged at the tail

    @property
    def is_tap(self) -> bool:
        """True for the judgments a tap/hold head/lift can get (W1..W5 and Miss)."""
        return self <= Judgment.MISS


TAP_HITS = (Judgment.W1, Judgment.W2, Judgment.W3, Judgment.W4, Judgment.W5)


def judge_scale(level: int) -> float:
    """StepMania's timing-window scale for judge difficulty ``level`` (1..8; 4 is the default)."""
    if not 1 <= level <= len(_JUDGE_SCALES):
        raise ValueError(f"judge difficulty must be 1..{len(_JUDGE_SCALES)}, got {level}")
    return _JUDGE_SCALES[level - 1]


@dataclass(frozen=True)
class TimingWindows:
    """Half-widths in seconds of every window a judge uses.

    ``w1``..``w5`` bound |press - note| for each tap judgment; ``mine`` is how close a
    press must be to a mine to set it off; ``hold`` is how long a hold may be let go
    before it is dropped; ``roll`` is the longest gap allowed between roll taps.
    """

    w1: float
    w2: float
    w3: float
    w4: float
    w5: float
    mine: float
    hold: float
    roll: float

    def __post_init__(self) -> None:
        taps = (self.w1, self.w2, self.w3, self.w4, self.w5)
        values = (*taps, self.mine, self.hold, self.roll)
        if not all(math.isfinite(v) and v > 0 for v in values):
            raise ValueError(f"timing windows must be positive finite seconds, got {values}")
        if any(a > b for a, b in zip(taps, taps[1:], strict=False)):
            raise ValueError(f"tap windows must widen from W1 to W5, got {taps}")

    @classmethod
    def from_base(
        cls,
        taps: tuple[float, float, float, float, float],
        mine: float,
        hold: float,
        roll: float,
        scale: float = 1.0,
        add: float = 0.0,
    ) -> TimingWindows:
        """Windows as StepMania computes them: every base window times ``scale``, plus ``add``."""
        if not (math.isfinite(scale) and scale > 0):
            raise ValueError(f"timing-window scale must be positive, got {scale}")
        w = [b * scale + add for b in (*taps, mine, hold, roll)]
        return cls(*w)

    @classmethod
    def stepmania(cls, scale: float = 1.0) -> TimingWindows:
        """StepMania defaults: 22.5/45/90/135/180 ms, mine 90, hold let-go 250, roll 500 ms."""
        return cls.from_base((0.0225, 0.045, 0.090, 0.135, 0.180), 0.090, 0.250, 0.500, scale)

    @classmethod
    def itg(cls, scale: float = 1.0) -> TimingWindows:
        """ITG (Simply Love): 21.5/43/102/135/180 ms, mine 70, hold 320, roll 350, each +1.5 ms."""
        return cls.from_base((0.0215, 0.043, 0.102, 0.135, 0.180), 0.070, 0.320, 0.350, scale, 0.0015)

    @classmethod
    def fa_plus(cls, scale: float = 1.0) -> TimingWindows:
        """Simply Love's FA+: ITG's Fantastic split at 13.5 ms, no Way Off: 13.5/21.5/43/102/135 ms, +1.5 ms."""
        return cls.from_base((0.0135, 0.0215, 0.043, 0.102, 0.135), 0.070, 0.320, 0.350, scale, 0.0015)

    @property
    def largest(self) -> float:
        """The widest window of any kind: StepMania declares a note missed only once it is this far past."""
        return max(self.w5, self.mine, self.hold, self.roll)

    @property
    def taps(self) -> tuple[float, float, float, float, float]:
        """The five tap windows, W1 first."""
        return (self.w1, self.w2, self.w3, self.w4, self.w5)

    def classify(self, abs_err: float) -> Judgment | None:
        """The tap judgment for an absolute timing error in seconds; None outside W5."""
        for judgment, window in zip(TAP_HITS, self.taps, strict=True):
            if abs_err <= window + EDGE_TOLERANCE:
                return judgment
        return None
