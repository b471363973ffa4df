"""The beat grid: beat numbers for measured beats, and a continuous piecewise-linear tempo fit.

Beat time is modelled as ``t(k) = t0 + sum of periods`` over beat numbers ``k``: a straight line per
constant-tempo segment, continuous where the tempo changes (as StepMania's #BPMS are). Segments are
found by optimal partitioning (least squares per segment plus a BIC-style penalty per change), so a
tempo step becomes one BPM change and a ramp a staircase of short segments. The fitted BPMs are then
snapped to the roundest decimal that moves no beat by more than the fit's scatter (at least
``SNAP_TOL_S``). A tempo change stays only with the evidence for it (``CHANGE_EVIDENCE``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["TempoFit", "fit_tempo", "grid_times", "number_beats", "noise_sigma"]

MIN_SEGMENT = 4  # beats: a tempo segment is at least one bar
SIGMA_FLOOR_S = 0.0005  # measurement noise is assumed no smaller than this
SNAP_TOL_S = 0.0007  # a rounder BPM is taken if no beat moves more than this
OUTLIER_SIGMAS = 5.0
PHASE_TOL = 0.2  # a gap this far from a whole number of beats means the tracker changed phase
CHANGE_EVIDENCE = 250.0  # a tempo change is kept when dropping it costs this many noise variances (see _merge)
SEGMENT_FIT = 2.5
IRREGULAR = 0.08  # a beat whose two intervals differ by more than this fraction of a beat is dropped


class TempoFit(NamedTuple):
    """``periods[j]`` (seconds a beat) holds from beat ``starts[j]`` on; beat 0 is at ``t0``."""

    t0: float
    starts: tuple[int, ...]
    bpms: tuple[float, ...]
    sigma: float  # estimated timing noise of the measured beats (seconds)
    rms: float  # residual RMS of the measured beats (seconds)
    used: np.ndarray  # mask of the measurements kept by the fit


def number_beats(times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Beat numbers for increasing beat times that may skip beats or go astray: ``(numbers, kept mask)``.

    Only regular beats are kept (each one halfway between its neighbours, within ``IRREGULAR``
    of a beat); gaps count as whole local periods (a running median of the kept intervals), so
    a missed beat or a stretch where the tracker wandered costs nothing.
    """
    times = np.asarray(times, dtype=np.float64)
    n = times.shape[0]
    k = np.zeros(n, dtype=np.int64)
    keep = np.ones(n, dtype=bool)
    if n < 3:
        return k, keep
    d = np.diff(times)
    second = np.abs(d[1:] - d[:-1])
    local = _running_median(d)
    regular = second < IRREGULAR * np.minimum(local[1:], local[:-1])
    keep[1:-1] = regular
    keep[0], keep[-1] = regular[0], regular[-1]
    idx = np.flatnonzero(keep)
    if idx.size < 2:
        return k, keep
    runs = _runs(times[idx])
    main = max(range(len(runs)), key=lambda r: runs[r].shape[0])
    numbers: list[np.ndarray | None] = [None] * len(runs)
    numbers[main] = _run_steps(runs[main])
    for order in (range(main + 1, len(runs)), range(main - 1, -1, -1)):
        ref = main
        for r in order:
            numbers[r] = _join(runs[ref], numbers[ref], runs[r], after=r > ref)
            if numbers[r] is not None:
                ref = r
    for r, sel in enumerate(np.split(idx, np.cumsum([len(x) for x in runs])[:-1])):
        if numbers[r] is None:
            keep[sel] = False
        else:
            k[sel] = numbers[r]
    return k - k[keep].min(), keep


def _run_steps(t: np.ndarray) -> np.ndarray:
    """Beat numbers within one run (gaps of whole periods counted)."""
    if t.shape[0] < 2:
        return np.zeros(t.shape[0], dtype=np.int64)
    d = np.diff(t)
    return np.concatenate(([0], np.cumsum(np.maximum(1, np.round(d / _running_median(d)).astype(np.int64)))))


def _runs(t: np.ndarray) -> list[np.ndarray]:
    """Split beat times where a gap is not a whole number of periods (the tracker changed phase)."""
    d = np.diff(t)
    ratio = d / _running_median(d)
    cuts = np.flatnonzero(np.abs(ratio - np.round(ratio)) > PHASE_TOL) + 1
    return np.split(t, cuts)


def _period_at(t: np.ndarray, k: np.ndarray, end: bool) -> float:
    """Beat period near one end of a numbered run (a line through its last/first 8 beats)."""
    sel = slice(-8, None) if end else slice(0, 8)
    tt, kk = t[sel], k[sel]
    return float(np.polyfit(kk, tt, 1)[0]) if kk.shape[0] >= 2 and kk[-1] > kk[0] else 0.0


def _join(ref_t: np.ndarray, ref_k: np.ndarray | None, t: np.ndarray, after: bool) -> np.ndarray | None:
    """Number run ``t`` from its numbered neighbour; None when it sits off the neighbour's beat phase."""
    if ref_k is None:
        return None
    own = _run_steps(t)
    p_ref, p_own = _period_at(ref_t, ref_k, after), _period_at(t, own, not after)
    p_own = p_own or p_ref
    if p_ref <= 0:
        return None
    gap = (t[0] - ref_t[-1]) if after else (ref_t[0] - t[-1])
    early, late = (p_ref, p_own) if after else (p_own, p_ref)
    n = _gap_beats(gap, early, late)
    if n is None:
        return None
    if after:
        return own + int(ref_k[-1]) + n
    return own - int(own[-1]) + int(ref_k[0]) - n


def _gap_beats(gap: float, early: float, late: float) -> int | None:
    """Beats in a gap: ``a`` beats of the earlier tempo then ``b`` of the later one, ``a`` as large as
    fits (a tempo changes where the music first shows it); None when no whole count fits."""
    tol = PHASE_TOL * min(early, late)
    for a in range(int(gap / early + PHASE_TOL), -1, -1):
        rest = gap - a * early
        b = int(round(rest / late))
        if b >= 0 and a + b >= 1 and abs(rest - b * late) <= tol:
            return a + b
    return None


def _running_median(d: np.ndarray, half: int = 4) -> np.ndarray:
    """Median of each value's ``2 * half + 1`` neighbourhood (mirrored at the ends)."""
    mode = "reflect" if d.shape[0] > half else "edge"
    return np.median(np.lib.stride_tricks.sliding_window_view(np.pad(d, half, mode=mode), 2 * half + 1), axis=1)


def noise_sigma(k: np.ndarray, t: np.ndarray) -> float:
    """Robust timing-noise estimate from second differences of consecutive beats."""
    consecutive = (np.diff(k[:-1]) == 1) & (np.diff(k[1:]) == 1)
    e = (t[2:] - 2 * t[1:-1] + t[:-2])[consecutive]
    if e.size < 4:
        return SIGMA_FLOOR_S
    return max(SIGMA_FLOOR_S, 1.4826 * float(np.median(np.abs(e - np.median(e)))) / np.sqrt(6.0))


def _partition(k: np.ndarray, t: np.ndarray, penalty: float) -> list[int]:
    """Indices where segments start (optimal partitioning, line fit per segment)."""
    m = k.shape[0]
    kf = k.astype(np.float64)
    sums = [np.concatenate(([0.0], np.cumsum(v))) for v in (np.ones(m), kf, t, kf * kf, kf * t, t * t)]
    best = np.full(m + 1, np.inf)
    best[0] = -penalty
    prev = np.zeros(m + 1, dtype=np.int64)
    for j in range(MIN_SEGMENT, m + 1):
        i = np.arange(0, j - MIN_SEGMENT + 1)
        n, sk, st, skk, skt, stt = (s[j] - s[i] for s in sums)
        var_k = skk - sk * sk / n
        cov = skt - sk * st / n
        sse = stt - st * st / n - np.where(var_k > 0, cov * cov / np.maximum(var_k, 1e-12), 0.0)
        total = best[i] + np.maximum(sse, 0.0) + penalty
        a = int(np.argmin(total))
        best[j], prev[j] = total[a], i[a]
    if not np.isfinite(best[m]):
        return [0]
    starts, j = [], m
    while j > 0:
        starts.append(int(prev[j]))
        j = int(prev[j])
    return sorted(starts)


def _design(k: np.ndarray, knots: list[int]) -> np.ndarray:
    kf = k.astype(np.float64)
    return np.column_stack([np.ones_like(kf), kf] + [np.maximum(0.0, kf - q) for q in knots])


def _solve(k: np.ndarray, t: np.ndarray, knots: list[int]) -> tuple[np.ndarray, float]:
    """Least squares by the normal equations on scaled columns, times about 0 (a small system: LAPACK's SVD,
    threaded by OpenBLAS, costs ten times more on a busy machine)."""
    a = _design(k, knots)
    scale = np.maximum(np.max(np.abs(a), axis=0), 1e-12)
    shift = float(np.mean(t))
    b = a / scale
    gram = np.einsum("ij,ik->jk", b, b)
    try:
        coef = np.linalg.solve(gram, np.einsum("ij,i->j", b, t - shift)) / scale
    except np.linalg.LinAlgError:  # collinear columns (two knots on the same beat): the general solver
        coef, *_ = np.linalg.lstsq(a, t - shift, rcond=None)
    coef[0] += shift
    r = t - a @ coef
    return coef, float(np.sum(r * r))


def _continuous(k: np.ndarray, t: np.ndarray, seg_starts: list[int]) -> tuple[list[int], np.ndarray]:
    """Knots (beat numbers) between segments, each placed on the best whole beat near its boundary."""
    knots = []
    for s in seg_starts[1:]:
        knots.append(int(k[s - 1]))
    for j, s in enumerate(seg_starts[1:]):
        candidates = range(int(k[s - 1]) - 1, int(k[s]) + 1)
        sse = {q: _solve(k, t, knots[:j] + [q] + knots[j + 1:])[1] for q in candidates}
        least = min(sse.values())
        # Ties (no beat measured between): the tempo changes as late as the music allows.
        knots[j] = max(q for q, e in sse.items() if e <= least * (1 + 1e-6) + 1e-12)
    coef, _ = _solve(k, t, knots)
    return knots, coef


def grid_times(k: np.ndarray, t0: float, starts: tuple[int, ...] | list[int], periods: np.ndarray) -> np.ndarray:
    """Times of beat numbers ``k`` on a grid (first segment extended backwards, the last forwards)."""
    kf = np.asarray(k, dtype=np.float64)
    out = t0 + periods[0] * kf
    for j in range(1, len(starts)):
        out = out + (periods[j] - periods[j - 1]) * np.maximum(0.0, kf - starts[j])
    return out


def _snap(k: np.ndarray, t: np.ndarray, starts: list[int], periods: np.ndarray) -> tuple[float, np.ndarray]:
    """Round each BPM to the fewest decimals that move no beat by more than the fit's own RMS scatter (at
    least ``SNAP_TOL_S``); refit ``t0``."""
    fitted = grid_times(k, 0.0, starts, periods)
    t0 = float(np.mean(t - fitted))
    fitted = fitted + t0
    tol = max(SNAP_TOL_S, float(np.sqrt(np.mean((t - fitted) ** 2))))
    bpms = 60.0 / periods
    for j in range(len(bpms)):
        for decimals in range(0, 4):
            trial = bpms.copy()
            trial[j] = round(float(bpms[j]), decimals)
            g = grid_times(k, 0.0, starts, 60.0 / trial)
            shift = float(np.mean(t - g))
            if decimals == 3 or np.max(np.abs(g + shift - fitted)) <= tol:
                bpms = trial
                break
    g = grid_times(k, 0.0, starts, 60.0 / bpms)
    return float(np.mean(t - g)), bpms


def _robust_sigma(r: np.ndarray) -> float:
    return max(SIGMA_FLOOR_S, 1.4826 * float(np.median(np.abs(r - np.median(r)))))


def change_evidence(k: np.ndarray, t: np.ndarray, knots: list[int]) -> list[float]:
    """Each knot's evidence: how much worse the fit is without it, in the fit's own robust noise variance."""
    coef, sse = _solve(k, t, knots)
    sigma = _robust_sigma(t - _design(k, knots) @ coef)
    return [(_solve(k, t, knots[:j] + knots[j + 1:])[1] - sse) / (sigma * sigma) for j in range(len(knots))]


def _merge(k: np.ndarray, t: np.ndarray, knots: list[int], coef: np.ndarray) -> tuple[list[int], np.ndarray]:
    """Drop tempo changes one at a time, the least supported first, until each left has ``CHANGE_EVIDENCE``.

    A real performance's beats drift together over several beats (a fill pushed ahead, a held chord), so
    its residuals are not independent and the partition's BIC penalty keeps changes nobody played: on real
    songs those cost at most ~130 noise variances to drop, a 2 BPM step of a tempo ramp 450 and more. A change
    whose following beats scatter (robustly) more than ``SEGMENT_FIT`` times the song's noise is no new tempo either
    (a song's last hits, a rubato ending).
    """
    knots = list(knots)
    while knots:
        evidence = change_evidence(k, t, knots)
        coef, _ = _solve(k, t, knots)
        r = t - _design(k, knots) @ coef
        sigma = _robust_sigma(r)
        for j, q in enumerate(knots):  # the beats after a change must keep the new tempo as steadily as the song
            after = (k >= q) & (k < (knots[j + 1] if j + 1 < len(knots) else np.inf))
            if _robust_sigma(r[after]) > SEGMENT_FIT * sigma:
                evidence[j] = 0.0
        weakest = int(np.argmin(evidence))
        if evidence[weakest] >= CHANGE_EVIDENCE:
            break
        del knots[weakest]
        coef, _ = _solve(k, t, knots)
    return knots, coef


def fit_tempo(k: np.ndarray, t: np.ndarray) -> TempoFit:
    """Fit the grid to measured beats ``t`` numbered ``k`` (increasing); outliers are dropped and refit."""
    k = np.asarray(k, dtype=np.int64)
    t = np.asarray(t, dtype=np.float64)
    used = np.ones(k.shape[0], dtype=bool)
    sigma = noise_sigma(k, t)
    for _ in range(3):
        kk, tt = k[used], t[used]
        penalty = 3.0 * np.log(max(kk.shape[0], 2)) * sigma * sigma  # BIC: 3 parameters a change
        seg = _partition(kk, tt, penalty)
        knots, coef = _merge(kk, tt, *_continuous(kk, tt, seg))
        resid = t - _design(k, knots) @ coef
        bad = np.abs(resid) > max(OUTLIER_SIGMAS * sigma, 0.004)
        if not np.any(bad & used) or np.sum(used & ~bad) < 2 * MIN_SEGMENT:
            break
        used &= ~bad
    starts = [int(kk[0])] + knots
    periods = np.cumsum(coef[1:])
    t0, bpms = _snap(kk, tt, starts, periods)
    rms = float(np.sqrt(np.mean((tt - grid_times(kk, t0, starts, 60.0 / bpms)) ** 2)))
    return TempoFit(t0, tuple(starts), tuple(float(b) for b in bpms), sigma, rms, used)
