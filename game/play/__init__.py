"""GL-free play rules: timing windows, the judge, score/combo/life/grades and the play session."""

from game.play.judge import HoldState, Judge, JudgmentEvent
from game.play.scoring import (
    Combo,
    LifeBar,
    LifeRules,
    ScoreKeeper,
    ScoreWeights,
    TimingStats,
    grade,
    possible_points,
    timing_stats,
)
from game.play.session import REPORT_NAMES, LiveState, PlaySession
from game.play.snapshot import PlayerSnapshot, PlaySnapshot
from game.play.windows import EDGE_TOLERANCE, TAP_HITS, Judgment, TimingWindows, judge_scale

__all__ = [
    "EDGE_TOLERANCE",
    "REPORT_NAMES",
    "TAP_HITS",
    "Combo",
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
    "TimingStats",
    "TimingWindows",
    "grade",
    "judge_scale",
    "possible_points",
    "timing_stats",
]
