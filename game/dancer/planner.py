"""GL-free step planner: a chart's notes turned into timed foot plants on the mat's panels.

Each steppable note (tap, hold, roll, lift) becomes a plant of one foot on its panel that touches down at
the note's time; rows of two notes are jumps (both feet); a hold keeps its foot down until the hold's end;
a foot standing on a panel moves off it before a mine passes there. Foot choice follows a cost: the left
panel with the left foot, the right with the right, up and down with the foot that keeps the body facing
forward, no crossovers, alternation in streams. Speed limits are part of feasibility: a foot that cannot
reach a panel in time (a 1000 BPM stream) skips that note and takes a later one, so the dancer never
teleports and never falls behind the song. Times stay float64 song seconds throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from game.chart.notes import NoteKind, NoteTrack
from game.dancer.layout import DOWN, HOME_XZ, LEFT, RIGHT, UP, lateral, sole_target

__all__ = ["FootPlan", "StepPlan", "plan_steps", "swing_bounds"]

FAR = 1e15  # stands for "before the song" / "after the song": finite, so no inf - inf can ever occur
V_MAX = 4.5  # average horizontal foot speed limit over a swing, m/s
T_TAP = 0.07  # the shortest lift-and-retap of a foot, s
T_SWING_MIN = 0.09  # the shortest step to another spot, s
HOLD_SLACK = 0.2  # a hold may be let go this much before its end when the foot is needed elsewhere, s
MINE_MARGIN = 0.05  # a foot leaves a mine's panel this long before the mine passes, s
HOME_AFTER = 1.2  # a foot idle this long after its last plant walks back to its home spot, s
HOME_WALK = 0.35  # how long that walk takes, s
STEPPED = (NoteKind.TAP, NoteKind.HOLD, NoteKind.ROLL, NoteKind.LIFT)


def swing_bounds(distance: float) -> float:
    """The shortest swing (s) that moves a foot ``distance`` metres within the speed limit."""
    if distance < 1e-6:
        return T_TAP
    return max(T_SWING_MIN, distance / V_MAX)


@dataclass(frozen=True)
class FootPlan:
    """One foot's plants, in time order. Plant k touches down at ``down[k]`` on ``xz[k]`` (sole centre)
    and lifts off at ``up[k]``; between ``up[k]`` and ``down[k + 1]`` the foot swings."""

    down: np.ndarray  # (K,) float64; down[0] = -FAR (standing at home before the song)
    up: np.ndarray  # (K,) float64; up[-1] = FAR
    xz: np.ndarray  # (K, 2) float64
    panel: np.ndarray  # (K,) int: panel 0..3, -1 for the home spot


@dataclass(frozen=True)
class StepPlan:
    """Both feet's plants plus, per note of the track, the foot that takes it (-1: none)."""

    feet: tuple[FootPlan, FootPlan]
    note_foot: np.ndarray  # (N,) int8
    dropped: int  # steppable notes no foot could reach in time (or a third panel of a row)
    mine_hits: int  # mines a foot could not leave in time


@dataclass
class _Foot:
    index: int
    down: list[float] = field(default_factory=lambda: [-FAR])
    hold_end: list[float] = field(default_factory=lambda: [-FAR])
    xz: list[np.ndarray] = field(default_factory=list)
    panel: list[int] = field(default_factory=lambda: [-1])

    def __post_init__(self) -> None:
        self.xz.append(HOME_XZ[self.index].copy())

    @property
    def free_at(self) -> float:
        """The earliest time this foot may lift off its current plant (a hold's last moments may go)."""
        return max(self.down[-1], self.hold_end[-1] - HOLD_SLACK)

    def can_reach(self, xz: np.ndarray, t: float) -> bool:
        return t - self.free_at >= swing_bounds(float(np.linalg.norm(xz - self.xz[-1])))

    def plant(self, t: float, xz: np.ndarray, panel: int, hold_end: float) -> None:
        self.down.append(t)
        self.hold_end.append(max(hold_end, t))
        self.xz.append(np.asarray(xz, np.float64))
        self.panel.append(panel)


def _facing_cost(left_xz: np.ndarray, right_xz: np.ndarray) -> float:
    """0 when the feet line runs straight across the body (left to right), growing as it turns."""
    d = right_xz - left_xz
    across, along = float(lateral(d)), float(d[1])
    return 1.0 - across / max(math.hypot(across, along), 1e-9)


class _Ahead:
    """The chart's steppable notes, for looking ahead over a hold."""

    def __init__(self, notes: NoteTrack) -> None:
        keep = notes.mask(*STEPPED) & np.isfinite(notes.time)
        self.time, self.panel = notes.time[keep], notes.panel[keep]

    def during(self, start: float, end: float, panel: int) -> int:
        """How many notes on ``panel`` come after ``start`` and before ``end``."""
        lo, hi = np.searchsorted(self.time, [start, end], side="right")
        return int((self.panel[lo:hi] == panel).sum())


def _cost(feet: list[_Foot], moves: dict[int, tuple[int, float, np.ndarray]], t: float, last_foot: int,
          ahead: _Ahead) -> float:
    """The cost of moving each foot in ``moves`` (foot -> (panel, hold end, target xz)) at time ``t``."""
    cost = 0.0
    spot = [feet[0].xz[-1], feet[1].xz[-1]]
    for f, (panel, end, xz) in moves.items():
        foot = feet[f]
        distance = float(np.linalg.norm(xz - foot.xz[-1]))
        if not foot.can_reach(xz, t):
            cost += 1000.0
        elif t - swing_bounds(distance) < foot.hold_end[-1]:
            cost += 20.0  # lets a hold go early
        if end > t:  # while this foot holds, the other takes every note: not those on this foot's side
            cost += 60.0 * ahead.during(t, end, LEFT if f == 0 else RIGHT)
        if (panel == LEFT and f == 1) or (panel == RIGHT and f == 0):
            cost += 50.0
        if len(moves) == 1 and f == last_foot and not feet[1 - f].hold_end[-1] > t:
            cost += 1.5  # a double step while the other foot is free
        cost += distance
        spot[f] = xz
    if float(lateral(spot[0])) > float(lateral(spot[1])) + 0.01:
        cost += 100.0  # crossover: the left foot right of the right foot
    return cost + 3.0 * _facing_cost(spot[0], spot[1])


def _walk_home(foot: _Foot, before: float) -> None:
    """Send an idle foot back to its home spot if it has stood elsewhere long enough before ``before``."""
    if foot.panel[-1] == -1 and np.allclose(foot.xz[-1], HOME_XZ[foot.index]):
        return
    at = foot.free_at + HOME_AFTER
    if at + HOME_WALK < before - HOME_AFTER:
        foot.plant(at + HOME_WALK, HOME_XZ[foot.index], -1, -FAR)


def _dodge_mine(feet: list[_Foot], t: float, panel: int) -> int:
    """Move every foot standing on ``panel`` off it before ``t``; returns how many could not."""
    hits = 0
    for foot in feet:
        if foot.panel[-1] != panel:
            continue
        home = HOME_XZ[foot.index]
        if foot.can_reach(home, t - MINE_MARGIN):
            foot.plant(t - MINE_MARGIN, home, -1, -FAR)
        else:
            hits += 1
    return hits


def _assign(feet: list[_Foot], t: float, panels: list[tuple[int, float, int]], last_foot: int,
            ahead: _Ahead) -> dict[int, int]:
    """Choose feet for one row's (panel, hold end, note) entries; returns note -> foot for those taken."""
    if len(panels) >= 2:
        (pa, ea, na), (pb, eb, nb) = panels[:2]
        options = []
        for fa in (0, 1):
            moves = {fa: (pa, ea, sole_target(pa, fa)), 1 - fa: (pb, eb, sole_target(pb, 1 - fa))}
            options.append((_cost(feet, moves, t, last_foot, ahead), fa))
        cost, fa = min(options)
        if cost < 1000.0:
            feet[fa].plant(t, sole_target(pa, fa), pa, ea)
            feet[1 - fa].plant(t, sole_target(pb, 1 - fa), pb, eb)
            return {na: fa, nb: 1 - fa}
    taken: dict[int, int] = {}
    for panel, end, note in panels[:2]:
        options = [(_cost(feet, {f: (panel, end, sole_target(panel, f))}, t, last_foot, ahead), f)
                   for f in (0, 1) if f not in taken.values()]
        cost, f = min(options)
        if cost < 1000.0:
            feet[f].plant(t, sole_target(panel, f), panel, end)
            taken[note] = f
            last_foot = f
    return taken


def _events(notes: NoteTrack) -> list[tuple[float, int, list[tuple[int, float, int]]]]:
    """Chronological (time, kind, entries): kind 0 mines (dodged first), 1 rows of steppable notes."""
    stepped = notes.mask(*STEPPED) & np.isfinite(notes.time)
    mines = (notes.kind == int(NoteKind.MINE)) & np.isfinite(notes.time)
    rows: dict[tuple[float, int], list[tuple[int, float, int]]] = {}
    for kind, mask in ((0, mines), (1, stepped)):
        for i in np.flatnonzero(mask):
            key = (float(notes.time[i]), kind)
            entries = rows.setdefault(key, [])
            if all(p != int(notes.panel[i]) for p, _, _ in entries):
                entries.append((int(notes.panel[i]), float(notes.end_time[i]), int(i)))
    return [(t, kind, sorted(entries, key=lambda e: (e[0] in (DOWN, UP), e[0])))
            for (t, kind), entries in sorted(rows.items())]


def _finish(foot: _Foot) -> FootPlan:
    """Lift-off times: as late as the next swing allows, a hold kept to its end unless the foot is needed."""
    down = np.array(foot.down)
    xz = np.array(foot.xz)
    hold_end = np.array(foot.hold_end)
    up = np.full(len(down), FAR)
    for k in range(len(down) - 1):
        distance = float(np.linalg.norm(xz[k + 1] - xz[k]))
        free = max(down[k], min(hold_end[k], down[k + 1] - swing_bounds(distance)))
        available = down[k + 1] - free
        desired = min(0.16 + 0.5 * distance, 0.4)
        swing = min(available, max(swing_bounds(distance), min(desired, 0.75 * available)))
        up[k] = down[k + 1] - swing
    return FootPlan(down=down, up=up, xz=xz, panel=np.array(foot.panel, np.int64))


def plan_steps(notes: NoteTrack) -> StepPlan:
    """Plan both feet's plants for ``notes`` (any NoteTrack; its times are song seconds)."""
    feet = [_Foot(0), _Foot(1)]
    note_foot = np.full(len(notes), -1, np.int8)
    stepped = int((notes.mask(*STEPPED) & np.isfinite(notes.time)).sum())
    hits, last_foot = 0, 1
    ahead = _Ahead(notes)
    for t, kind, entries in _events(notes):
        for foot in feet:
            _walk_home(foot, t)
        if kind == 0:
            for panel, _, _ in entries:
                hits += _dodge_mine(feet, t, panel)
            continue
        for note, f in _assign(feet, t, entries, last_foot, ahead).items():
            note_foot[note] = f
            last_foot = f
    for foot in feet:
        _walk_home(foot, FAR)
    dropped = stepped - int((note_foot >= 0).sum())
    return StepPlan(feet=(_finish(feet[0]), _finish(feet[1])), note_foot=note_foot, dropped=dropped,
                    mine_hits=hits)
