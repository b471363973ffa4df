"""The judging preset registry: every name the settings accept is one row with windows, weights, life and grades."""

import pytest

from game.config import Settings, validated
from game.play import PlaySession, ScoreKeeper
from game.play.presets import JUDGE_PRESETS, judge_preset
from game.play.windows import TimingWindows
from game.screens.option_rows import option_rows
from tests.unit.tracks import TAP, track


def test_every_preset_gives_windows_scaled_by_the_judge_scale() -> None:
    assert judge_preset("stepmania").windows(1.0) == TimingWindows.stepmania(1.0)
    assert judge_preset("itg").windows(0.5) == TimingWindows.itg(0.5)
    for preset in JUDGE_PRESETS.values():
        assert preset.windows(2.0).w1 > preset.windows(1.0).w1


def test_an_unknown_preset_is_an_error_not_stepmania() -> None:
    with pytest.raises(ValueError, match=r"unknown judging preset 'dance'; known: stepmania, itg, fa\+"):
        judge_preset("dance")
    with pytest.raises(ValueError):
        validated("judge_preset", "dance")


def test_the_options_row_lists_the_registry() -> None:
    row = next(r for r in option_rows(lambda: ("simple",)) if getattr(r, "attr", None) == "judge_preset")
    assert tuple(row.choices()) == tuple(JUDGE_PRESETS)
    assert Settings().judge_preset in JUDGE_PRESETS


def test_a_preset_grade_rule_grades_the_play() -> None:
    keeper = ScoreKeeper(track((1.0, 0, TAP), (2.0, 1, TAP)), judge_preset("itg").scoring)
    assert keeper.grade() == "D" and keeper.grade_percent == 0.0
    assert ScoreKeeper(track((1.0, 0, TAP))).grade() == judge_preset("stepmania").grade({}, 0.0)


def test_a_session_for_a_preset_judges_scores_and_grades_by_it() -> None:
    preset = judge_preset("itg")
    session = PlaySession.for_preset(track((1.0, 0, TAP)), preset, judge_scale=0.5, players=2)
    assert session.report(0)["preset"] == "itg"
    for judge, keeper in zip(session.judges, session.keepers, strict=True):
        assert judge.windows == preset.windows(0.5)
        assert keeper.rules is preset.scoring
        assert keeper.weights is preset.score_weights and keeper.life.rules is preset.life
        assert keeper.rules.grades is preset.grade_rule
        assert judge.vanish_worst == preset.vanish_worst and judge.mines_on_press == preset.mines_on_press
