"""The life bar, as StepMania's ``LifeMeterBar`` runs it (``docs/RULES.md``, rule 5).

Life starts at ``start`` and lives in [0, 1]. Each row's judgment, each hold result and each mine hit
changes it by the preset's table, with two rules on top:

* HarshHotLifePenalty: while the bar is full ("hot", at least ``hot``), any loss is at least ``hot_penalty``
  (a LetGo is exactly that).
* RegenComboAfterMiss: a loss adds ``regen_after_miss`` to a count (never past ``max_regen_after_miss``);
  each judgment that would not lose life takes one off that count first, and gains nothing while it is
  still above zero.

With failing on, the bar failing (reaching 0) freezes it; with failing off it goes on from 0. Life is
added up in 32-bit floats, as StepMania does, so a bar lands on 0 (or 1) exactly when StepMania's does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from game.play.windows import Judgment


@dataclass(frozen=True)
class LifeRules:
    """Life changes per judgment and the bar's rules (the defaults are StepMania 5's)."""

    w1: float = 0.008
    w2: float = 0.008
    w3: float = 0.004
    w4: float = 0.0
    w5: float = -0.04
    miss: float = -0.08
    hold_ok: float = 0.008  # Held
    hold_ng: float = -0.08  # LetGo
    mine_hit: float = -0.16
    hold_missed: float = 0.0  # MissedHold
    start: float = 0.5
    hot: float = 1.0
    hot_penalty: float = 0.10  # HarshHotLifePenalty; 0 turns it off
    regen_after_miss: int = 5
    max_regen_after_miss: int = 5

    def delta(self, judgment: Judgment) -> float:
        """The table's life change for one judgment."""
        return getattr(self, judgment.name.lower())  # fields are named after the judgments


class LifeBar:
    """Life in [0, 1]. With ``fail_enabled``, reaching 0 fails the player and freezes the bar."""

    def __init__(self, rules: LifeRules, fail_enabled: bool = True) -> None:
        self.rules = rules
        self.fail_enabled = fail_enabled
        self.value = rules.start
        self.failed = False
        self.regen_wait = 0  # judgments still to come before life is regained (RegenComboAfterMiss)

    def apply(self, judgment: Judgment) -> None:
        """Change life for a row's judgment, a hold result or a mine hit."""
        delta = self.rules.delta(judgment)
        hot = self.rules.hot_penalty > 0 and np.float32(self.value) >= np.float32(self.rules.hot)
        if hot and judgment == Judgment.HOLD_NG:
            delta = -self.rules.hot_penalty
        elif hot and judgment != Judgment.HOLD_OK and delta < 0:
            delta = min(delta, -self.rules.hot_penalty)
        self.change(delta)

    def change(self, delta: float) -> None:
        """Change life by ``delta`` through the regain rule, clamped to [0, 1]."""
        rules = self.rules
        if delta >= 0:
            self.regen_wait = max(self.regen_wait - 1, 0)
            if self.regen_wait > 0:
                delta = 0.0
        else:
            self.regen_wait = max(self.regen_wait,
                                  min(rules.max_regen_after_miss, self.regen_wait + rules.regen_after_miss))
        if self.failed:
            return
        total = np.float32(self.value) + np.float32(delta)  # float32 + float32: a float32, as in StepMania
        self.value = float(min(np.float32(1.0), max(np.float32(0.0), total)))
        if self.value <= 0.0 and self.fail_enabled:
            self.failed = True
