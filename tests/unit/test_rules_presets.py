"""docs/RULES.md rule 2: ITG and FA+ are whole presets; one mixed replay scores differently in each."""

from __future__ import annotations

import pytest

from game.input.events import PanelEvent
from game.play.presets import JUDGE_PRESETS, judge_preset
from game.play.session import PlaySession
from game.play.windows import Judgment
from game.screens.option_rows import option_rows
from tests.unit.tracks import HOLD, MINE, TAP, track

J = Judgment

# One tap a second, each stepped at its own offset; a hold held through; a mine stepped on.
CHART = track((1.0, 0, TAP), (2.0, 1, TAP), (3.0, 2, TAP), (4.0, 3, TAP), (5.0, 0, TAP), (6.0, 1, HOLD, 7.0),
              (8.0, 2, TAP), (9.0, 3, MINE))
OFFSETS = {1.0: 0.010, 2.0: 0.020, 3.0: -0.040, 4.0: 0.100, 5.0: 0.150, 8.0: -0.130}


def replay() -> list[PanelEvent]:
    events = []
    for t, panel in ((1.0, 0), (2.0, 1), (3.0, 2), (4.0, 3), (5.0, 0), (8.0, 2)):
        down = t + OFFSETS[t]
        events += [PanelEvent(0, panel, True, down), PanelEvent(0, panel, False, down + 0.05)]
    events += [PanelEvent(0, 1, True, 6.0), PanelEvent(0, 1, False, 7.1)]  # the hold, W1 and Held
    events += [PanelEvent(0, 3, True, 9.02), PanelEvent(0, 3, False, 9.06)]  # onto the mine
    return sorted(events, key=lambda e: e.t)


# The row judgments each preset gives those offsets (10, 20, -40, 100, 150, -130 ms; the hold's head at 0):
#   StepMania 22.5/45/90/135/180:       W1 W1 W2 W4 W5 W4, head W1
#   ITG 23/44.5/103.5/136.5/181.5:      W1 W1 W2 W3 W5 W4, head W1
#   FA+ 15/23/44.5/103.5/136.5:         W1 W2 W3 W4 (150 ms: nothing, a Miss) W5, head W1
EXPECTED = {
    # PercentScoreWeight / dance points; possible: 7 rows x W1 + 1 hold x Held
    "stepmania": ({"W1": 3, "W2": 1, "W4": 2, "W5": 1}, 3 + 3 + 2 + 0 + 0 + 0 + 3 + 3 - 2, 7 * 3 + 3),  # 12/24
    "itg": ({"W1": 3, "W2": 1, "W3": 1, "W4": 1, "W5": 1}, 5 + 5 + 4 + 2 - 6 + 0 + 5 + 5 - 6, 7 * 5 + 5),  # 14/40
    "fa+": ({"W1": 2, "W2": 1, "W3": 1, "W4": 1, "W5": 1, "Miss": 1},
            5 + 5 + 4 + 2 - 12 + 0 + 5 + 5 - 6, 7 * 5 + 5),  # 8/40
}


@pytest.mark.parametrize("name", ["stepmania", "itg", "fa+"])
def test_one_replay_three_presets(name: str) -> None:
    session = PlaySession.for_preset(CHART, judge_preset(name))
    session.feed(replay())
    session.advance(100.0)
    report = session.report(0)
    rows, actual, possible = EXPECTED[name]
    got = {k: v for k, v in report["row_judgments"].items() if v and k in ("W1", "W2", "W3", "W4", "W5", "Miss")}
    assert got == rows
    assert report["row_judgments"]["Held"] == 1 and report["row_judgments"]["HitMine"] == 1
    assert report["dance_points"] == {"actual": actual, "possible": possible}
    assert report["score_percent"] == {"stepmania": 50.0, "itg": 35.0, "fa+": 20.0}[name]
    assert report["preset"] == name


def test_itg_and_fa_plus_are_whole_presets() -> None:
    itg, fa = judge_preset("itg"), judge_preset("fa+")
    assert [itg.score_weights.points(j) for j in J] == [5, 4, 2, 0, -6, -12, 5, 0, -6, 0]
    assert itg.grade_weights == itg.score_weights
    assert [fa.score_weights.points(j) for j in J] == [5, 5, 4, 2, 0, -12, 5, 0, -6, 0]
    life = itg.life
    assert (life.w5, life.miss, life.mine_hit, life.hold_ng, life.hold_ok) == (-0.05, -0.10, -0.05, -0.08, 0.008)
    assert (life.regen_after_miss, life.max_regen_after_miss) == (5, 10)
    assert (fa.life.w3, fa.life.w4, fa.life.w5) == (0.008, 0.004, 0.0)
    w = itg.windows(1.0)
    assert w.taps == pytest.approx((0.023, 0.0445, 0.1035, 0.1365, 0.1815))
    assert (w.hold, w.roll, w.mine) == pytest.approx((0.3215, 0.3515, 0.0715))
    assert itg.grade_rule.tiers[0] == ("****", 100.0) and itg.grade_rule.tiers[-1][0] == "D"
    assert len(itg.grade_rule.tiers) == 17 and fa.grade_rule == itg.grade_rule
    assert itg.scoring.combo_worst == J.W3 and fa.scoring.combo_worst == J.W4  # a Great keeps the combo
    assert itg.vanish_worst == J.W3 and fa.vanish_worst == J.W4


def test_fa_plus_is_in_the_registry_and_the_options() -> None:
    assert list(JUDGE_PRESETS) == ["stepmania", "itg", "fa+"]
    row = next(r for r in option_rows(lambda: ("simple",)) if getattr(r, "attr", None) == "judge_preset")
    assert "fa+" in row.choices() and dict(row.shown)["fa+"] == "FA+"


@pytest.mark.parametrize("name", ["stepmania", "itg", "fa+"])
def test_the_replay_judges_alike_at_any_frame_rate(name: str) -> None:
    def report(fps: float | None) -> dict:
        session = PlaySession.for_preset(CHART, judge_preset(name))
        events = replay()
        if fps is None:
            session.feed(events)
        else:
            k = 0
            for frame in range(int(11 * fps)):
                now = frame / fps
                batch = []
                while k < len(events) and events[k].t <= now:
                    batch.append(events[k])
                    k += 1
                session.feed(batch)
                session.advance(now)
        session.advance(100.0)
        return session.report(0)

    assert report(30.0) == report(240.0) == report(None)
