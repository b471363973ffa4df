"""PlaySession.snapshot: what the views read of a play, immutable, cheap, and the only way in from outside play/."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from game.input.events import PanelEvent
from game.play import PlaySession, PlaySnapshot, TimingWindows
from game.play.windows import Judgment
from tests.unit.tracks import HOLD, MINE, TAP, track

ROOT = Path(__file__).resolve().parents[2]
CHART = track((1.0, 0, TAP), (1.3, 1, TAP), (2.0, 2, HOLD, 3.0), (2.5, 0, MINE), (4.0, 3, TAP))
# What a view would have to read off a judge or a score keeper: only game/play/ may.
JUDGE_INTERNALS = {"judges", "keepers", "panels_down", "vanished", "hold_result", "active_holds"}


def _session(players: int = 1) -> PlaySession:
    session = PlaySession(CHART, TimingWindows.stepmania(), players=players)
    session.feed([PanelEvent(0, 0, True, 1.01), PanelEvent(0, 0, False, 1.05),  # W1-ish, vanishes
                  PanelEvent(0, 2, True, 2.0)])  # the hold's head, held down
    session.advance(2.2)
    return session


def test_snapshot_shows_each_players_notes_holds_panels_and_hud() -> None:
    session = _session(players=2)
    snap = session.snapshot(2.2)
    assert isinstance(snap, PlaySnapshot) and snap.t == 2.2 and len(snap.players) == 2
    one, two = snap.players
    judge = session.judges[0]
    assert np.array_equal(one.judgment, judge.judgment) and np.array_equal(one.hidden, judge.vanished)
    assert np.array_equal(one.hold_outcome, judge.hold_result)
    assert one.holds == tuple(judge.active_holds(2.2)) and [h.note_index for h in one.holds] == [2]
    assert one.pressed == (False, False, True, False) and two.pressed == (False,) * 4
    assert snap.pressed == (False, False, True, False), "the dance mat lights what any player holds"
    live = session.live(0)
    assert (one.life, one.combo, one.score_percent, one.failed) == (live.life, live.combo, live.score_percent,
                                                                    live.failed)
    assert one.last_judgment == live.last_judgment == Judgment.W1 and one.last_judgment_t == 2.0
    assert one.last_offset == pytest.approx(0.0)
    assert two.last_judgment == Judgment.MISS and two.last_offset is None and two.combo == 0, \
        "player 2 stood still: the tap at 1.3 s was missed 0.5 s later, and a miss has no offset"
    assert one.hidden[0] and not one.hidden[1]


def test_snapshot_is_immutable_and_copies_no_chart() -> None:
    session = _session()
    first, later = session.snapshot(2.2), session.snapshot(2.3)
    player = first.players[0]
    with pytest.raises(AttributeError):
        player.life = 0.0  # type: ignore[misc]
    for array in (player.judgment, player.hidden, player.hold_outcome, player.notes.time, player.notes.panel):
        assert not array.flags.writeable
        with pytest.raises(ValueError):
            array[0] = 0
    judge = session.judges[0]
    assert np.shares_memory(player.hidden, judge.vanished) and np.shares_memory(player.judgment, judge.judgment)
    assert np.shares_memory(player.notes.beat, CHART.beat), "the chart's notes are shared, not copied"
    assert later.players[0].hidden is player.hidden, "the views are made once per session, not per frame"
    assert judge.vanished.flags.writeable, "the judge still writes its own arrays"


def test_no_judge_internals_are_read_outside_play() -> None:
    """Views, screens, bench and commands read a play through its snapshot, live state and reports only."""
    found = []
    for path in sorted((ROOT / "game").rglob("*.py")):
        if (ROOT / "game" / "play") in path.parents:
            continue
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Attribute) and node.attr in JUDGE_INTERNALS:
                found.append(f"{path.relative_to(ROOT)}:{node.lineno} .{node.attr}")
    assert not found, found
