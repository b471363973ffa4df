"""The grid of a song with one tempo: seeded from the envelope's spectrum, grown out from the music's middle.

1. The exact tempo near the chosen level from the onset envelope's spectrum, a first phase where the
   envelope sums highest on that grid (:mod:`game.audio.pulse`).
2. Around the middle of the music every grid beat's attack is measured and a line fitted to the clear
   ones (outliers dropped); each round doubles the span, until the grid covers the file. The first
   round looks ``WIDE_S`` early: the envelope peaks after the attacks.
3. The grid and its half-beat shift are both grown; the beat goes on the one whose attacks are
   stronger and keep time more tightly (:func:`pulse.beat_phase`).

Whether a song keeps one tempo is decided before (``game.audio.beats``); :func:`steady_grid` returns None
only when the grid finds fewer than ``MIN_BEATS`` clear attacks.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from game.audio.onsets import attack_times
from game.audio.pulse import PhaseChoice, beat_phase, comb_phase, refine_bpm

__all__ = ["Measured", "SteadyGrid", "envelope_at", "measure_beats", "music_span", "steady_grid"]

SEED_BEATS = 8  # the first round measures this many beats either side of the middle
WIDE_S = 0.06  # the first round's window before the seed (the envelope lags)
WINDOW_S = 0.025  # later rounds: at most this either side of the grid...
WINDOW_BEATS = 0.12  # ... and at most this share of a beat
FLOOR = 0.2  # an attack counts when it rises at least this share of the median attack
OUTLIER_S = 0.004  # residuals beyond max(this, 4 robust sigmas) are dropped from the line
MIN_BEATS = 8
SILENT_DB = -35.0  # the music spans the 0.5 s blocks louder than this against the file's RMS


class Measured(NamedTuple):
    """Grid beats measured: their numbers, attack times and strengths (clear attacks only)."""

    k: np.ndarray
    t: np.ndarray
    strength: np.ndarray


class SteadyGrid(NamedTuple):
    """One tempo over the file: ``t(k) = t0 + k * period``, the beats it measured, and the phase choice."""

    t0: float
    period: float
    beats: Measured
    phase: PhaseChoice


def music_span(x: np.ndarray, sr: int) -> tuple[float, float]:
    """First and last second of the file louder than ``SILENT_DB`` against its RMS (0.5 s blocks)."""
    block = max(1, sr // 2)
    n = x.shape[0] // block
    if n == 0:
        return 0.0, x.shape[0] / sr
    rms = np.sqrt(np.mean(x[: n * block].astype(np.float64).reshape(n, block) ** 2, axis=1))
    ref = float(np.sqrt(np.mean(x.astype(np.float64) ** 2))) + 1e-12
    loud = np.flatnonzero(rms > ref * 10 ** (SILENT_DB / 20))
    if loud.size == 0:
        return 0.0, x.shape[0] / sr
    return float(loud[0] * block / sr), float((loud[-1] + 1) * block / sr)


def envelope_at(env: np.ndarray, fps: float, t: np.ndarray, after: float = 0.05) -> np.ndarray:
    """The onset envelope's peak in the ``after`` seconds after each time (its lag), as a beat strength."""
    frames = np.round(np.asarray(t) * fps).astype(np.int64)
    span = max(1, int(round(after * fps)))
    idx = np.clip(frames[:, None] + np.arange(span + 1)[None, :], 0, env.shape[0] - 1)
    return env[idx].max(axis=1)


def measure_beats(x: np.ndarray, sr: int, k: np.ndarray, g: np.ndarray, before: float, after: float,
                  floor: float | None = None) -> tuple[Measured, float]:
    """The clear attacks near grid times ``g`` (numbers ``k``); returns them and the strength floor used."""
    found = attack_times(x, sr, g, before=before, after=after)
    if floor is None:
        positive = found.strength[found.strength > 0]
        floor = FLOOR * float(np.median(positive)) if positive.size else np.inf
    ok = (found.strength > floor) & (found.times > g - 0.9 * before) & (found.times < g + 0.9 * after)
    return Measured(k[ok], found.times[ok], found.strength[ok]), floor


def _line(k: np.ndarray, t: np.ndarray) -> tuple[float, float, np.ndarray]:
    """``t0, period`` of a line through the beats, outliers dropped; and the mask of those kept."""
    used = np.ones(k.shape[0], dtype=bool)
    t0, period = float(t[0]), 0.5
    for _ in range(4):
        if np.sum(used) < 2:
            break
        period, t0 = (float(v) for v in np.polyfit(k[used].astype(np.float64), t[used], 1))
        r = t - (t0 + period * k)
        sigma = 1.4826 * float(np.median(np.abs(r[used] - np.median(r[used]))))
        bad = np.abs(r) > max(OUTLIER_S, 4.0 * sigma)
        if not np.any(bad & used):
            break
        used = ~bad
    return t0, period, used


def _scatter(beats: Measured, t0: float, period: float) -> float:
    """Robust timing scatter (seconds) of measured beats around the line ``t0 + k * period``."""
    if beats.k.shape[0] < 2:
        return np.inf
    r = beats.t - (t0 + period * beats.k)
    return 1.4826 * float(np.median(np.abs(r - np.median(r))))


def _grid_range(t0: float, period: float, lo: float, hi: float) -> np.ndarray:
    return np.arange(int(np.ceil((lo - t0) / period)), int(np.floor((hi - t0) / period)) + 1)


def _grow(x: np.ndarray, sr: int, t0: float, period: float, span: tuple[float, float]
          ) -> tuple[float, float, Measured]:
    """Fit the line from the middle of the music outwards; returns it and the beats of the last round."""
    middle = 0.5 * (span[0] + span[1])
    k_mid = int(round((middle - t0) / period))
    half = SEED_BEATS
    window = min(WINDOW_S, WINDOW_BEATS * period)
    floor = None
    duration = x.shape[0] / sr
    while True:
        ks = np.arange(k_mid - half, k_mid + half + 1)
        g = t0 + period * ks
        inside = (g >= 0) & (g <= duration)
        ks, g = ks[inside], g[inside]
        first = half == SEED_BEATS
        beats, floor = measure_beats(x, sr, ks, g, WIDE_S if first else window, window, None if first else floor)
        if beats.k.shape[0] >= 4:
            t0, period, used = _line(beats.k, beats.t)
        if ks.shape[0] == 0 or (g[0] - period <= 0 and g[-1] + period >= duration):
            return t0, period, beats
        half *= 2


def steady_grid(x: np.ndarray, sr: int, env: np.ndarray, fps: float, bpm: float) -> SteadyGrid | None:
    """The one-tempo grid of the music near ``bpm``, or None when one tempo does not hold over it."""
    bpm = refine_bpm(env, fps, bpm)
    period = 60.0 / bpm
    span = music_span(x, sr)
    t0 = comb_phase(env, fps, period, *span)
    grids = [_grow(x, sr, t0 + shift * period, period, span) for shift in (0.0, 0.5)]
    strength = [envelope_at(env, fps, t + p * _grid_range(t, p, span[0], span[1])) for t, p, _ in grids]
    scatter = [_scatter(beats, t, p) for t, p, beats in grids]
    phase = beat_phase(strength[0], strength[1], (scatter[0], scatter[1]))
    t0, period, _ = grids[1 if phase.shift else 0]
    window = min(WINDOW_S, WINDOW_BEATS * period)
    ks = _grid_range(t0, period, 0.0, x.shape[0] / sr)
    beats, _ = measure_beats(x, sr, ks, t0 + period * ks, window, window)
    if beats.k.shape[0] < MIN_BEATS:
        return None
    return SteadyGrid(t0, period, beats, phase)
