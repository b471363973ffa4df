"""Judging presets: one registry row per rule set (timing windows, score weights, life rules, grade rule).

Settings, the options screen and the play builder read presets only through ``JUDGE_PRESETS`` and
``judge_preset``; an unknown name is an error, never a silent StepMania. Adding a preset is one row here.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from game.play.scoring import LifeRules, ScoreWeights, grade
from game.play.windows import Judgment, TimingWindows

__all__ = ["JUDGE_PRESETS", "JudgePreset", "judge_preset"]

GradeRule = Callable[..., str]  # (counts, percent, *, total_taps, failed) -> grade letters


@dataclass(frozen=True)
class JudgePreset:
    """One rule set: ``windows(scale)`` gives its timing windows at a judge scale."""

    name: str
    label: str  # as the options screen shows it
    make_windows: Callable[[float], TimingWindows]
    score_weights: ScoreWeights = field(default_factory=ScoreWeights)
    life: LifeRules = field(default_factory=LifeRules)
    grade_rule: GradeRule = grade

    def windows(self, scale: float = 1.0) -> TimingWindows:
        """The preset's windows, every one times ``scale`` (judge difficulty)."""
        return self.make_windows(scale)

    def grade(self, counts: Mapping[Judgment, int], percent: float, *, total_taps: int,
              failed: bool = False) -> str:
        """The letter grade of a play under this preset."""
        return self.grade_rule(counts, percent, total_taps=total_taps, failed=failed)


JUDGE_PRESETS: dict[str, JudgePreset] = {p.name: p for p in (
    JudgePreset("stepmania", "StepMania", TimingWindows.stepmania),
    JudgePreset("itg", "ITG", TimingWindows.itg),
)}


def judge_preset(name: str) -> JudgePreset:
    """The preset called ``name``; ValueError naming the known ones otherwise."""
    try:
        return JUDGE_PRESETS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown judging preset {name!r}; known: {', '.join(JUDGE_PRESETS)}") from None
