"""Judging presets: one registry row per rule set -- timing windows, both weight tables, life, grades, combo,
which arrows vanish and how mines go off. ``docs/RULES.md`` cites the
StepMania 5, ITGmania and Simply Love source each value comes from.

Settings, the options screen and the play builder read presets only through ``JUDGE_PRESETS`` and
``judge_preset``; an unknown name is an error, never a silent StepMania. Adding a preset is one row here.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from game.play.grades import GradeScale
from game.play.life import LifeRules
from game.play.scoring import ScoreWeights, ScoringRules
from game.play.windows import Judgment, TimingWindows

__all__ = ["JUDGE_PRESETS", "JudgePreset", "judge_preset"]


@dataclass(frozen=True)
class JudgePreset:
    """One rule set: ``windows(scale)`` gives its timing windows at a judge scale, ``scoring`` the rest."""

    name: str
    label: str  # as the options screen shows it
    make_windows: Callable[[float], TimingWindows]
    scoring: ScoringRules = field(default_factory=ScoringRules)
    vanish_worst: Judgment = Judgment.W3  # MinTNSToHideNotes
    mines_on_press: bool = True  # a fresh press within the mine window sets a mine off (not only holding)

    def windows(self, scale: float = 1.0) -> TimingWindows:
        """The preset's windows, every one times ``scale`` (judge difficulty)."""
        return self.make_windows(scale)

    @property
    def score_weights(self) -> ScoreWeights:
        """The percent score's weights (PercentScoreWeight)."""
        return self.scoring.score_weights

    @property
    def grade_weights(self) -> ScoreWeights:
        """The grade's weights (GradeWeight)."""
        return self.scoring.grade_weights

    @property
    def life(self) -> LifeRules:
        """The life bar's rules."""
        return self.scoring.life

    @property
    def grade_rule(self) -> GradeScale:
        """The grade tiers."""
        return self.scoring.grades

    def grade(self, rows: Mapping[Judgment, int], percent: float, *, failed: bool = False) -> str:
        """The letter grade for StepMania's judgment counts and a grade percent under this preset."""
        return self.scoring.grades.grade(rows, percent, failed=failed)


_ITG_LIFE = LifeRules(0.008, 0.008, 0.004, 0.0, -0.05, -0.10, 0.008, -0.08, -0.05, 0.0,
                      max_regen_after_miss=10)
_FA_PLUS_LIFE = LifeRules(0.008, 0.008, 0.008, 0.004, 0.0, -0.10, 0.008, -0.08, -0.05, 0.0,
                          max_regen_after_miss=10)

JUDGE_PRESETS: dict[str, JudgePreset] = {p.name: p for p in (
    JudgePreset("stepmania", "StepMania", TimingWindows.stepmania),
    JudgePreset("itg", "ITG", TimingWindows.itg,
                ScoringRules(ScoreWeights.itg(), ScoreWeights.itg(), _ITG_LIFE, GradeScale.simply_love())),
    JudgePreset("fa+", "FA+", TimingWindows.fa_plus,
                ScoringRules(ScoreWeights.fa_plus(), ScoreWeights.fa_plus(), _FA_PLUS_LIFE,
                             GradeScale.simply_love(), combo_worst=Judgment.W4),
                vanish_worst=Judgment.W4),
)}


def judge_preset(name: str) -> JudgePreset:
    """The preset called ``name``; ValueError naming the known ones otherwise."""
    try:
        return JUDGE_PRESETS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown judging preset {name!r}; known: {', '.join(JUDGE_PRESETS)}") from None
