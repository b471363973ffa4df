"""GL-free play rules: timing windows, the judge, score/combo/life/grades and the play session."""

from game.play.grades import GradeScale, full_combo
from game.play.judge import HoldState, Judge, JudgmentEvent
from game.play.life import LifeBar, LifeRules
from game.play.rows import row_judgment
from game.play.scoring import (
    Combo,
    ScoreKeeper,
    ScoreWeights,
    ScoringRules,
    TimingStats,
    possible_points,
    timing_stats,
    truncated_percent,
)
from game.play.session import REPORT_NAMES, LiveState, PlaySession
from game.play.snapshot import PlayerSnapshot, PlaySnapshot
from game.play.windows import EDGE_TOLERANCE, TAP_HITS, Judgment, TimingWindows, judge_scale

__all__ = [
    "EDGE_TOLERANCE",
    "REPORT_NAMES",
    "TAP_HITS",
    "Combo",
    "GradeScale",
    "HoldState",
    "Judge",
    "Judgment",
    "JudgmentEvent",
    "LifeBar",
    "LifeRules",
    "LiveState",
    "PlaySession",
    "PlaySnapshot",
    "PlayerSnapshot",
    "ScoreKeeper",
    "ScoreWeights",
    "ScoringRules",
    "TimingStats",
    "TimingWindows",
    "full_combo",
    "judge_scale",
    "possible_points",
    "row_judgment",
    "timing_stats",
    "truncated_percent",
]
