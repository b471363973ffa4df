"""PlaySession: routing, reports, live HUD state, failing, finishing and a perfect run."""

from __future__ import annotations

import numpy as np
import pytest

from game.chart.notes import NoteTrack
from game.input.events import PanelEvent
from game.play.session import PlaySession
from game.play.windows import Judgment, TimingWindows
from tests.unit.tracks import FAKE, HOLD, LIFT, MINE, ROLL, TAP, track

SM = TimingWindows.stepmania()




CHART = track(
    (1.0, 0, TAP), (1.0, 3, TAP),  # jump
    (1.5, 1, TAP),
    (2.0, 2, HOLD, 3.0),
    (2.5, 0, MINE),
    (3.5, 1, ROLL, 4.5),
    (4.0, 3, FAKE),
    (5.0, 0, LIFT),
    (5.5, 2, TAP), (5.5, 3, TAP),
)


def perfect_inputs(notes: NoteTrack, player: int = 0) -> list[PanelEvent]:
    """Every note stepped exactly on time; mines left alone; fakes ignored."""
    out = []
    for t, end, panel, kind in zip(notes.time, notes.end_time, notes.panel.tolist(), notes.kind, strict=True):
        if kind == TAP:
            out += [PanelEvent(player, panel, True, t), PanelEvent(player, panel, False, t + 0.05)]
        elif kind == HOLD:
            out += [PanelEvent(player, panel, True, t), PanelEvent(player, panel, False, end + 0.01)]
        elif kind == ROLL:
            taps = np.arange(t, end + 0.2, 0.2)
            out += [PanelEvent(player, panel, pressed, s + (0.0 if pressed else 0.05))
                    for s in taps for pressed in (True, False)]
        elif kind == LIFT:
            out += [PanelEvent(player, panel, True, t - 0.3), PanelEvent(player, panel, False, t)]
    return out


def play(session: PlaySession, events: list[PanelEvent], fps: float = 60.0, until: float = 8.0) -> None:
    """Run the session like the game loop: feed each frame's events, then advance to the frame."""
    events = sorted(events, key=lambda e: e.t)
    k = 0
    for frame in range(int(until * fps)):
        now = frame / fps
        batch = []
        while k < len(events) and events[k].t <= now:
            batch.append(events[k])
            k += 1
        session.feed(batch)
        session.advance(now)


def test_perfect_run_is_100_percent_aaaa() -> None:
    session = PlaySession(CHART, SM)
    play(session, perfect_inputs(CHART))
    assert session.finished(8.0)
    report = session.report(0)
    assert report == {
        "preset": None,
        "judgments": {"W1": 8, "W2": 0, "W3": 0, "W4": 0, "W5": 0, "Miss": 0, "Held": 2, "LetGo": 0,
                      "MissedHold": 0, "HitMine": 0},
        "row_judgments": {"W1": 6, "W2": 0, "W3": 0, "W4": 0, "W5": 0, "Miss": 0, "Held": 2, "LetGo": 0,
                          "MissedHold": 0, "HitMine": 0},
        "dance_points": {"actual": 6 * 3 + 2 * 3, "possible": 6 * 3 + 2 * 3},
        "score_percent": 100.0,
        "grade_percent": 100.0,
        "grade": "AAAA",
        "max_combo": 8,
        "failed": False,
        "timing_error_ms": {"mean": 0.0, "std": 0.0, "max_abs": 0.0},
        "offsets_ms": [0.0] * 8,  # every timed hit (8 taps and heads), in order
    }


def test_report_statistics_of_an_imperfect_run() -> None:
    notes = track((1.0, 0, TAP), (2.0, 1, TAP), (3.0, 2, TAP), (4.0, 3, TAP))
    session = PlaySession(notes, SM)
    session.feed([PanelEvent(0, 0, True, 1.01), PanelEvent(0, 1, True, 1.97), PanelEvent(0, 2, True, 3.05)])
    session.advance(10.0)
    r = session.report(0)
    assert r["judgments"]["W1"] == 1 and r["judgments"]["W2"] == 1 and r["judgments"]["W3"] == 1
    assert r["judgments"]["Miss"] == 1
    assert r["score_percent"] == 100 * (3 + 2 + 1 + 0) / 12  # PercentScoreWeight: a Miss costs nothing
    assert r["grade_percent"] == 100 * (2 + 2 + 1 - 8) / 8  # GradeWeight: it costs 8
    assert r["grade"] == "D" and r["max_combo"] == 3
    assert r["timing_error_ms"]["mean"] == pytest.approx((10.0 - 30.0 + 50.0) / 3)
    assert r["timing_error_ms"]["std"] == pytest.approx(np.std([10.0, -30.0, 50.0]))
    assert r["timing_error_ms"]["max_abs"] == pytest.approx(50.0)


def test_two_players_are_routed_and_scored_apart() -> None:
    session = PlaySession(CHART, SM, players=2)
    play(session, perfect_inputs(CHART, player=1))
    assert session.report(1)["grade"] == "AAAA"
    idle = session.report(0)
    assert idle["judgments"]["Miss"] == 8 and idle["judgments"]["MissedHold"] == 2
    assert idle["score_percent"] == 0.0


def test_events_for_absent_player_are_ignored() -> None:
    session = PlaySession(CHART, SM, players=1)
    assert session.feed([PanelEvent(1, 0, True, 1.0)]) == []
    session.advance(1.1)
    assert session.live(0).combo == 0


def test_batch_is_sorted_before_judging() -> None:
    notes = track((1.0, 0, TAP), (1.1, 0, TAP))
    session = PlaySession(notes, SM)
    batch = [PanelEvent(0, 0, True, 1.1), PanelEvent(0, 0, False, 1.05), PanelEvent(0, 0, True, 1.0)]
    out = session.feed(batch)
    assert [(p, e.note_index, e.judgment) for p, e in out] == [(0, 0, Judgment.W1), (0, 1, Judgment.W1)]


def test_live_state_for_the_hud() -> None:
    session = PlaySession(CHART, SM)
    start = session.live(0)
    assert (start.combo, start.life, start.score_percent, start.last_judgment) == (0, 0.5, 0.0, None)
    session.feed([PanelEvent(0, 0, True, 1.0), PanelEvent(0, 3, True, 1.02)])
    live = session.live(0)
    assert live.combo == 2 and live.life == pytest.approx(0.508)
    assert live.last_judgment == Judgment.W1 and live.last_judgment_t == 1.02
    assert live.score_percent == 100 * 3 / 24  # the jump is one row: 3 of 6 rows x 3 + 2 holds x 3


def test_failing_ends_the_session_unless_disabled() -> None:
    notes = track(*[(0.5 + 0.1 * k, k % 4, TAP) for k in range(20)])
    failing = PlaySession(notes, SM)
    play(failing, [], until=1.6)  # the seventh miss (at 1.1 + 0.5 s) empties the bar: 0.5 - 7 x 0.08 < 0
    assert not failing.live(0).failed
    play(failing, [], until=2.0)
    assert failing.live(0).failed and failing.finished(2.0)
    assert failing.report(0)["grade"] == "F"
    lenient = PlaySession(notes, SM, fail_enabled=False)
    play(lenient, [], until=2.0)
    assert not lenient.report(0)["failed"] and lenient.report(0)["grade"] == "D"
    assert lenient.live(0).life == 0.0


def test_finished_only_after_last_deadline() -> None:
    session = PlaySession(track((1.0, 0, HOLD, 2.0)), SM)
    assert not session.finished(1.9)
    assert session.finished(2.01)
    assert PlaySession(NoteTrack.empty(), SM).finished(0.0)


def test_one_track_per_player() -> None:
    easy, hard = track((1.0, 0, TAP)), track((1.0, 0, TAP), (1.0, 1, TAP))
    session = PlaySession([easy, hard], SM, players=2)
    session.advance(5.0)
    assert session.report(0)["judgments"]["Miss"] == 1 and session.report(1)["judgments"]["Miss"] == 2
    with pytest.raises(ValueError, match="note track"):
        PlaySession([easy], SM, players=2)
    with pytest.raises(ValueError, match="1 or 2 players"):
        PlaySession(easy, SM, players=3)
