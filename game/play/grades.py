"""Letter grades, as StepMania's ``PlayerStageStats::GetGrade`` gives them (``docs/RULES.md``, rule 1).

The grade percent is the grade points earned (the preset's GradeWeight table over StepMania's judgment
counts: one per row, one per hold, one per mine hit) over the grade points possible. The first tier
whose threshold it reaches is the grade. With ``tier02_is_all_w2s`` (StepMania 5's ``_fallback``), a full
combo of W1 is tier 1 (AAAA), a full combo of W2 or better tier 2 (AAA), and anything else is capped at
tier 3 (AA). A failed play grades ``failed_name``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from game.play.windows import Judgment

_TAPS = (Judgment.W1, Judgment.W2, Judgment.W3, Judgment.W4, Judgment.W5, Judgment.MISS)


@dataclass(frozen=True)
class GradeScale:
    """Grade tiers, best first, as (name, lowest grade percent); the last tier takes everything left."""

    tiers: tuple[tuple[str, float], ...]
    tier02_is_all_w2s: bool = False
    failed_name: str = "F"

    def __post_init__(self) -> None:
        if len(self.tiers) < 3 and self.tier02_is_all_w2s:
            raise ValueError("a full-combo grade scale needs at least three tiers")
        if not self.tiers:
            raise ValueError("a grade scale needs at least one tier")

    @classmethod
    def stepmania(cls) -> GradeScale:
        """StepMania 5's ``_fallback``: AAAA and AAA for full combos, then AA/A/B/C at 93/80/65/45 %, D."""
        return cls((("AAAA", 100.0), ("AAA", 100.0), ("AA", 93.0), ("A", 80.0), ("B", 65.0), ("C", 45.0),
                    ("D", -float("inf"))), tier02_is_all_w2s=True)

    @classmethod
    def simply_love(cls) -> GradeScale:
        """Simply Love's 17 tiers (ITG and FA+): four stars at 100 %, then 99/98/96 ... C- at 55 %, D."""
        names = ("****", "***", "**", "*", "S+", "S", "S-", "A+", "A", "A-", "B+", "B", "B-", "C+", "C", "C-")
        cuts = (100.0, 99.0, 98.0, 96.0, 94.0, 92.0, 89.0, 86.0, 83.0, 80.0, 76.0, 72.0, 68.0, 64.0, 60.0, 55.0)
        return cls((*zip(names, cuts, strict=True), ("D", -float("inf"))))

    def grade(self, rows: Mapping[Judgment, int], percent: float, *, failed: bool = False) -> str:
        """The grade for StepMania's judgment counts ``rows`` and the grade ``percent`` (0..100)."""
        if failed:
            return self.failed_name
        index = next((i for i, (_, cut) in enumerate(self.tiers) if percent >= cut), len(self.tiers) - 1)
        if self.tier02_is_all_w2s:
            if full_combo(rows, Judgment.W1):
                return self.tiers[0][0]
            if full_combo(rows, Judgment.W2):
                return self.tiers[1][0]
            index = max(index, 2)
        return self.tiers[index][0]


def full_combo(rows: Mapping[Judgment, int], worst: Judgment) -> bool:
    """StepMania's ``FullComboOfScore``: no LetGo, no row worse than ``worst``, at least one row.

    Mines do not count (``MineHitIncrementsMissCombo=false``), nor does a MissedHold (its head is a Miss).
    """
    if rows.get(Judgment.HOLD_NG, 0):
        return False
    if any(rows.get(j, 0) for j in _TAPS if j > worst):
        return False
    return any(rows.get(j, 0) for j in _TAPS if j <= worst)
