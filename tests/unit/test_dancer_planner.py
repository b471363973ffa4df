"""The dancer's step planner: a plant per note at the note's time, foot choice, holds, mines, speed limits."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest

from game.chart.notes import NoteKind, NoteTrack
from game.chart.timing import TimingMap
from game.dancer.layout import DOWN, HOME_XZ, LEFT, PANEL_XZ, RIGHT, UP, lateral, placement_of
from game.dancer.planner import FootPlan, StepPlan, plan_steps, swing_bounds
from game.stages.stage import StageError, load_stage

L, D, U, R = LEFT, DOWN, UP, RIGHT


def track(rows: Sequence[tuple], timing: TimingMap | None = None) -> NoteTrack:
    """A NoteTrack from (beat, panel[, kind[, length in beats]]) rows; beats become seconds by ``timing``
    (default 120 BPM, offset 0)."""
    timing = timing or TimingMap(0.0, [(0.0, 120.0)])
    rows = sorted(rows, key=lambda r: (r[0], r[1]))
    beat = np.array([r[0] for r in rows], np.float64)
    end_beat = beat + np.array([r[3] if len(r) > 3 else 0.0 for r in rows])
    kinds = np.array([int(r[2]) if len(r) > 2 else int(NoteKind.TAP) for r in rows], np.int8)
    _, row = np.unique(beat, return_inverse=True)
    return NoteTrack(time=np.asarray(timing.seconds_at(beat)), beat=beat,
                     end_time=np.asarray(timing.seconds_at(end_beat)), end_beat=end_beat,
                     panel=np.array([r[1] for r in rows], np.int8), kind=kinds, row=row.astype(np.int32))


def plant_at(foot: FootPlan, t: float) -> int:
    """The index of the plant of ``foot`` touching down at ``t`` (exactly)."""
    hits = np.flatnonzero(foot.down == t)
    assert len(hits) == 1, f"no single plant at {t}"
    return int(hits[0])


def check_swings(plan: StepPlan) -> None:
    """Every swing is at least as long as the speed limit allows, and lift-off comes before touchdown."""
    for foot in plan.feet:
        assert np.all(np.diff(foot.down) > 0)
        distance = np.linalg.norm(np.diff(foot.xz, axis=0), axis=1)
        swing = foot.down[1:] - foot.up[:-1]
        assert np.all(swing >= np.array([swing_bounds(d) for d in distance]) - 1e-9)
        assert np.all(foot.up >= foot.down)


def test_each_note_is_a_plant_on_its_panel_at_its_time() -> None:
    notes = track([(b, p) for b, p in enumerate([L, D, U, R, U, D, L, R])])
    plan = plan_steps(notes)
    assert plan.dropped == 0 and (plan.note_foot >= 0).all()
    for i in range(len(notes)):
        foot = plan.feet[plan.note_foot[i]]
        k = plant_at(foot, notes.time[i])
        assert foot.panel[k] == notes.panel[i]
    check_swings(plan)


def test_side_panels_take_their_own_foot_and_feet_never_cross() -> None:
    pattern = [L, R, L, U, R, D, L, D, R, U, U, D, D, L, R, U, L, D, R] * 4
    notes = track([(b * 0.5, p) for b, p in enumerate(pattern)])
    plan = plan_steps(notes)
    assert ((notes.panel == L) <= (plan.note_foot == 0)).all()
    assert ((notes.panel == R) <= (plan.note_foot == 1)).all()
    left, right = plan.feet
    for t in notes.time:
        lk = np.searchsorted(left.down, t, side="right") - 1
        rk = np.searchsorted(right.down, t, side="right") - 1
        assert lateral(left.xz[lk]) <= lateral(right.xz[rk]) + 0.01


def test_up_and_down_keep_the_body_facing_forward() -> None:
    # the left foot on the left panel: an up then a down note go to the right foot (facing stays forward)
    plan = plan_steps(track([(0, L), (1, U), (2, R)]))
    assert list(plan.note_foot) == [0, 1, 1]


def test_jumps_use_both_feet_at_once() -> None:
    notes = track([(0, L), (0, R), (2, U), (2, D), (4, L), (4, D)])
    plan = plan_steps(notes)
    for beat in (0, 2, 4):
        pair = plan.note_foot[notes.beat == beat]
        assert sorted(pair) == [0, 1]
    assert plan.note_foot[(notes.beat == 0) & (notes.panel == L)] == 0


def test_a_hold_keeps_its_foot_down_to_the_end() -> None:
    notes = track([(0, L, NoteKind.HOLD, 4.0), (1, D), (2, U), (3, R), (4.5, D)])
    plan = plan_steps(notes)
    left = plan.feet[0]
    assert plan.note_foot[0] == 0 and (plan.note_foot[1:4] == 1).all()
    k = plant_at(left, notes.time[0])
    assert left.up[k] >= notes.end_time[0]


def test_a_hold_goes_to_the_foot_the_notes_under_it_do_not_need() -> None:
    # a down hold under a right note: the left foot holds it, so the right foot is free for the right panel
    notes = track([(0, L), (1, U), (1.5, D, NoteKind.HOLD, 3.0), (2.5, R), (3.5, U)])
    plan = plan_steps(notes)
    assert plan.note_foot[2] == 0 and plan.note_foot[3] == 1


def test_mines_are_stepped_around() -> None:
    notes = track([(0, L), (1, D), (3, L, NoteKind.MINE), (4, L)])
    plan = plan_steps(notes)
    left = plan.feet[0]
    mine = notes.time[2]
    k = np.searchsorted(left.down, mine, side="right") - 1
    assert left.panel[k] != L and plan.mine_hits == 0
    np.testing.assert_allclose(left.xz[k], HOME_XZ[0])
    assert plan.note_foot[3] == 0  # and back on the panel for the next note


def test_1000_bpm_stream_stays_within_the_speed_limit_and_in_time() -> None:
    timing = TimingMap(0.0, [(0.0, 1000.0)])
    notes = track([(i * 0.25, [L, D, U, R][i % 4]) for i in range(2000)], timing)
    plan = plan_steps(notes)
    check_swings(plan)
    taken = plan.note_foot >= 0
    assert 0 < taken.sum() < len(notes) and plan.dropped == len(notes) - taken.sum()
    # the feet keep up with the song: the last plant of the stream is near its end, not seconds later
    last = max(f.down[f.panel >= 0].max() for f in plan.feet)
    assert notes.time[-1] - 0.2 <= last <= notes.time[-1]


@pytest.mark.parametrize("timing", [
    TimingMap(0.0, [(0.0, 0.5)]),
    TimingMap(0.3, [(0.0, 140.0), (8.0, 70.0)], stops=[(4.0, 1.5), (6.0, 0.25)], warps=[(10.0, 2.0)]),
    TimingMap(-36000.0, [(0.0, 120.0)]),
], ids=["0.5 bpm", "stops and warps", "10 hours in"])
def test_odd_timings_plan_cleanly(timing: TimingMap) -> None:
    notes = track([(b * 0.5, [L, U, R, D, L, R][b % 6]) for b in range(40)], timing)
    plan = plan_steps(notes)
    check_swings(plan)
    for foot in plan.feet:
        assert np.isfinite(foot.down).all() and np.isfinite(foot.up).all() and np.isfinite(foot.xz).all()
    # every note gets a plant unless two of them share one warped instant (on the same foot's side)
    distinct = len(np.unique(notes.time))
    assert (plan.note_foot >= 0).sum() >= min(distinct, len(notes))


def _stage_with(tmp_path: Path, dancer: str) -> Path:
    path = tmp_path / "simple.toml"
    path.write_text(f'[[models]]\npath = "models/simple_floor.glb"\n{dancer}', encoding="utf-8")
    return path


def test_stage_dancer_table_places_the_mat(tmp_path: Path) -> None:
    assets = Path(__file__).resolve().parents[2] / "assets"

    def placement(dancer: str) -> np.ndarray:
        return placement_of(load_stage(_stage_with(tmp_path, dancer), assets).dancer)

    np.testing.assert_allclose(placement(""), np.eye(4))  # no table: facing the camera at the origin
    follow_me = placement("[dancer]\nfacing_deg = 180\n")
    left_panel = follow_me @ np.array([PANEL_XZ[L][0], 0.0, PANEL_XZ[L][1], 1.0])
    assert left_panel[0] < 0  # back to the camera: the dancer's left is the screen's left (-x)
    m = placement("[dancer]\nposition = [1, 0, -2]\nscale = 1.2\n")
    np.testing.assert_allclose(m @ np.array([0.0, 1.0, 0.0, 1.0]), [1.0, 1.2, -2.0, 1.0])
    for bad, word in (("size = 2", "size"), ("scale = 0", "scale"), ("position = [0, 0]", "position"),
                      ('facing_deg = "north"', "facing_deg")):
        with pytest.raises(StageError, match=rf"simple\.toml.*{word}"):
            load_stage(_stage_with(tmp_path, f"[dancer]\n{bad}\n"), assets)
