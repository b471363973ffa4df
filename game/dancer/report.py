"""GL-free dancer report: when and where the animated feet really touch the mat, measured from ``pose(t)``.

For every steppable note the full pose is sampled around the note's time (every 2 ms, ±60 ms),
the soles' heights and positions are read off the skeleton, and the touchdown on the note's panel (sole
lowest point reaching the mat top, sole centre inside the panel's square) is refined by bisection. The plan
is never consulted: a foot that is late, short of its target or on the wrong square shows up as such.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from game.chart.notes import PANELS, NoteKind, NoteTrack
from game.dancer.layout import GROUND, LEFT, RIGHT, lateral, panel_under
from game.dancer.motion import DancerMotion
from game.dancer.planner import STEPPED
from game.dancer.skeleton import ANKLE_HEIGHT, joint_index

if TYPE_CHECKING:
    from game.chart.song import Chart

__all__ = ["dancer_report", "sole_points", "measure"]

WINDOW = 0.060  # s either side of a note searched for its touchdown
STEP = 0.002  # s between samples
CONTACT = 0.0001  # m: a sole this close to the mat top touches it
CROSS_MARGIN = 0.02  # m: the left sole this far right of the right sole is a crossover
# heel, sole centre and toe of a foot, in the ankle's frame
_SOLE = np.array([[0.0, -ANKLE_HEIGHT, -0.05], [0.0, -ANKLE_HEIGHT, 0.045], [0.0, -ANKLE_HEIGHT, 0.14]])
_ANKLES = (joint_index("l_ankle"), joint_index("r_ankle"))


def sole_points(motion: DancerMotion, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(height above the mat of each foot's lowest sole point (N, 2), sole centres' xz (N, 2, 2))."""
    world = motion.pose_batch(times).world[:, _ANKLES]  # (N, 2, 4, 4)
    points = np.einsum("nfij,pj->nfpi", world[..., :3, :3], _SOLE) + world[:, :, None, :3, 3]
    return points[..., 1].min(axis=-1) - GROUND, points[:, :, 1, [0, 2]]


def _touching(motion: DancerMotion, times: np.ndarray, panels: np.ndarray) -> np.ndarray:
    """(N, 2) bool: each foot touches panel ``panels[n]`` at ``times[n]``."""
    height, xz = sole_points(motion, times)
    return (height <= CONTACT) & (panel_under(xz) == panels[:, None])


def measure(motion: DancerMotion, notes: NoteTrack) -> dict[str, np.ndarray]:
    """Per steppable note: measured touchdown time (NaN if none), the foot (-1 if none), crossed feet."""
    idx = np.flatnonzero(notes.mask(*STEPPED) & np.isfinite(notes.time))
    times, panels = notes.time[idx], notes.panel[idx].astype(np.int64)
    offsets = np.arange(-WINDOW, WINDOW + STEP / 2, STEP)
    m = len(offsets)
    grid = (times[:, None] + offsets[None]).ravel()
    touch = _touching(motion, grid, np.repeat(panels, m)).reshape(len(idx), m, 2)
    starts = touch[:, 1:] & ~touch[:, :-1]  # (N, m-1, 2): touchdown between sample j and j+1
    # each foot's touchdown nearest the note; then the foot whose touchdown is nearer
    dist = np.where(starts, np.abs(offsets[1:])[None, :, None], np.inf)
    j = dist.argmin(axis=1)  # (N, 2)
    best = np.take_along_axis(dist, j[:, None, :], axis=1)[:, 0]  # (N, 2)
    foot = np.where(np.isfinite(best).any(axis=1), best.argmin(axis=1), -1)
    jf = j[np.arange(len(idx)), np.maximum(foot, 0)]
    lo, hi = times + offsets[jf], times + offsets[jf + 1]
    rows = np.arange(len(idx))
    for _ in range(11):  # bisect the touchdown to 1 µs
        mid = 0.5 * (lo + hi)
        down = _touching(motion, mid, panels)[rows, np.maximum(foot, 0)]
        hi, lo = np.where(down, mid, hi), np.where(down, lo, mid)
    # a touchdown belongs to the note on its panel nearest to it: one skipped in a fast stream gets none
    for panel in range(PANELS):
        on = panels == panel
        when, landed = times[on], hi[on]  # note times are sorted
        after = np.clip(np.searchsorted(when, landed), 1, max(len(when) - 1, 1))
        nearest = np.where(np.abs(when[after - 1] - landed) <= np.abs(when[after % len(when)] - landed),
                           after - 1, after % len(when))
        foot[np.flatnonzero(on)[nearest != np.arange(len(when))]] = -1
    touchdown = np.where(foot >= 0, hi, np.nan)
    _, xz = sole_points(motion, np.where(foot >= 0, hi, times))
    crossed = lateral(xz[:, 0]) > lateral(xz[:, 1]) + CROSS_MARGIN
    return {"note": idx, "touchdown": touchdown, "foot": foot, "crossed": crossed, "panel": panels}


def mine_hits(motion: DancerMotion, notes: NoteTrack) -> int:
    """Mines that pass while a sole stands on their panel."""
    idx = np.flatnonzero((notes.kind == int(NoteKind.MINE)) & np.isfinite(notes.time))
    if not len(idx):
        return 0
    return int(_touching(motion, notes.time[idx], notes.panel[idx].astype(np.int64)).any(axis=1).sum())


def dancer_report(chart: Chart, motion: DancerMotion | None = None) -> dict[str, Any]:
    """The demo report's ``dancer`` entry for ``chart``: contacts measured from the animated pose."""
    motion = motion or DancerMotion.from_chart(chart)
    result = measure(motion, chart.notes)
    hit = result["foot"] >= 0
    error_ms = (result["touchdown"][hit] - chart.notes.time[result["note"][hit]]) * 1e3
    panel, foot = result["panel"][hit], result["foot"][hit]
    wrong = ((panel == LEFT) & (foot == 1)) | ((panel == RIGHT) & (foot == 0))
    return {
        "notes": int(len(result["note"])),
        "contacts": int(hit.sum()),
        "contact_error_ms": {"mean": round(float(error_ms.mean()), 3) if hit.any() else 0.0,
                             "max_abs": round(float(np.abs(error_ms).max()), 3) if hit.any() else 0.0},
        "wrong_foot": int(wrong.sum()),
        "crossovers": int(result["crossed"][hit].sum()),
        "mine_hits": mine_hits(motion, chart.notes),
    }
