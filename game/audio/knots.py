"""Where exactly a tempo changes, when the beats alone cannot tell.

If ``m`` beats of the old tempo last as long as ``m'`` beats of the new one, a change at beat ``q``
and a change at ``q + m`` (with ``m' - m`` beats fewer) put the same beats on the music after
``q + m'``; only the notes between tell them apart. The fit picks the one whose 16th-note grid
catches more of the attack energy found there (a fill at the old tempo falls on the old grid).
"""

from __future__ import annotations

import numpy as np

from game.audio.onsets import attack_times
from game.audio.tempo import TempoFit, fit_tempo, grid_times

__all__ = ["settle_knots"]

MAX_SHIFT = 4  # beats of the old tempo tried past the fitted change
SAME_S = 0.002  # m old beats and m' new beats this close in length are indistinguishable by beats
CATCH_S = 0.006  # an attack this close to a slot is on the grid
BETTER = 1.2  # the alternative must catch this much more attack energy


def _caught(slots: np.ndarray, onsets: np.ndarray, power: np.ndarray) -> float:
    near = np.min(np.abs(onsets[:, None] - slots[None, :]), axis=1) < CATCH_S
    return float(np.sum(power[near]))


def _alternative(x: np.ndarray, sr: int, t_q: float, p_old: float, p_new: float, floor: float) -> tuple[int, int]:
    """``(m, m')`` of the best-supported later change, or ``(0, 0)`` to keep the fitted one."""
    for m in range(1, MAX_SHIFT + 1):
        m2 = int(round(m * p_old / p_new))
        if m2 < 1 or m2 == m or abs(m * p_old - m2 * p_new) > SAME_S:
            continue
        fitted = t_q + p_new / 4 * np.arange(4 * m2)
        later = t_q + p_old / 4 * np.arange(4 * m)
        w = min(p_old, p_new) / 12
        onsets, power = [], []
        for slots in (fitted, later):
            found = attack_times(x, sr, slots, before=w, after=w)
            ok = (np.abs(found.times - slots) < 0.9 * w) & (found.strength > floor)
            onsets += found.times[ok].tolist()
            power += found.strength[ok].tolist()
        if not onsets:
            continue
        order = np.argsort(onsets)
        o, p = np.asarray(onsets)[order], np.asarray(power)[order]
        distinct = np.concatenate(([True], np.diff(o) > 0.005))  # one attack found from both grids
        o, p = o[distinct], p[distinct]
        if _caught(later, o, p) > BETTER * _caught(fitted, o, p):
            return m, m2
    return 0, 0


def settle_knots(x: np.ndarray, sr: int, fit: TempoFit, k: np.ndarray, t: np.ndarray, strength: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, TempoFit]:
    """Move each tempo change later where the attacks say so; beats are renumbered and the grid refit."""
    floor = 0.2 * float(np.median(strength)) if strength.size else 0.0
    changed = False
    for j in range(len(fit.starts) - 1, 0, -1):
        q = fit.starts[j]
        periods = 60.0 / np.array(fit.bpms)
        t_q = float(grid_times(np.array([q]), fit.t0, fit.starts, periods)[0])
        m, m2 = _alternative(x, sr, t_q, periods[j - 1], periods[j], floor)
        if m == 0:
            continue
        keep = ~((k > q) & (k <= q + m2))
        k = np.where(k > q + m2, k - (m2 - m), k)[keep]
        t, strength = t[keep], strength[keep]
        changed = True
    return k, t, strength, fit_tempo(k, t) if changed else fit
