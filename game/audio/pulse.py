"""The pulse a chart follows: which tempo level is the beat, where the beat falls, and by what margin.

Tempo octave: each candidate level (the tracked tempo times 1/2, 2/3, 1, 3/2 or 2) is scored by the
strength of the onset envelope's periodicity at that tempo (the autocorrelation tempogram, averaged
over the stretch the level is heard) plus a log-normal tempo preference (``PRIOR_BPM``, ``PRIOR_OCTAVES``:
the resonance listeners tap along to, as in Ellis 2007 and librosa). The margin is the winning score
over the runner-up, in natural-log units: 0 is a coin toss, 0.3 means the winner's evidence is 35 %
stronger.

Phase: the grid and the grid shifted by half a beat are compared by the attack strength at their beats
(the onset envelope just after each beat) and, where both were measured, by how tightly their attacks
keep time (a drummer plays the beat to the grid; guitars and cymbals between the beats scatter more:
on one real song the off-beats are the louder attacks, but scatter five times as much). The margin is
the summed log ratio.

Exact tempo: the envelope's spectrum (its fundamental and harmonics at once) peaks at the beat rate
far more sharply than the tempogram's bins; :func:`refine_bpm` finds that peak near a level, and
:func:`comb_phase` the grid phase where the envelope sums highest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["POWERS_OF_TWO", "PRIOR_BPM", "PRIOR_OCTAVES", "RATIOS", "LevelChoice", "PhaseChoice", "beat_phase",
           "choose_level", "comb_phase", "level_strength", "refine_bpm", "tempogram"]

PRIOR_BPM = 120.0  # centre of the tempo preference (beats per minute)
PRIOR_OCTAVES = 1.0  # its standard deviation, in octaves
RATIOS = (0.5, 2 / 3, 1.0, 1.5, 2.0)  # tempo ratios tried against the tracked tempo
POWERS_OF_TWO = (0.5, 1.0, 2.0)
LEVEL_TOL = 0.03  # a level's strength: the tempogram's best bin within this fraction of its tempo
HARMONICS = 4  # the exact tempo: the envelope spectrum's fundamental plus its first harmonics
SEARCH = 0.04  # ... looked for within this fraction of the level's tempo
SCATTER_FLOOR_S = 0.001  # timing scatter below this counts as this (the measurement's own precision)
PAD = 8  # the spectrum is sampled this many times finer than the envelope's length resolves


@dataclass(frozen=True)
class LevelChoice:
    """The chosen tempo ratio, its margin over the runner-up and every level's score."""

    factor: float
    margin: float
    scores: dict[float, float]


@dataclass(frozen=True)
class PhaseChoice:
    """Whether the beat is on the grid's half-beats instead (``shift``), and the log strength ratio."""

    shift: bool
    margin: float


def tempogram(env: np.ndarray, win: int, step: int) -> np.ndarray:
    """librosa's autocorrelation tempogram (a centred Hann window of ``win`` frames, each column normalised to
    its lag 0) at every ``step``-th envelope frame only: ``(win, ceil(frames / step))``."""
    from scipy.signal import get_window

    n = env.shape[0]
    padded = np.pad(env, (win // 2, win // 2), mode="linear_ramp", end_values=(0, 0))
    frames = np.lib.stride_tricks.sliding_window_view(padded, win)[:n:step] * get_window("hann", win, fftbins=True)
    ac = np.fft.irfft(np.abs(np.fft.rfft(frames, 2 * win, axis=1)) ** 2, 2 * win, axis=1)[:, :win]
    ac /= np.maximum(np.max(np.abs(ac), axis=1, keepdims=True), np.finfo(np.float64).tiny)
    return ac.T


def _log_prior(bpm: float) -> float:
    return -0.5 * (np.log2(bpm / PRIOR_BPM) / PRIOR_OCTAVES) ** 2


def level_strength(strength: np.ndarray, bpms: np.ndarray, bpm: float) -> float:
    """The tempogram's periodicity strength at ``bpm`` (its best bin within ``LEVEL_TOL``)."""
    near = np.abs(np.log(np.maximum(bpms, 1e-9) / bpm)) <= np.log1p(LEVEL_TOL)
    return float(np.max(strength[near])) if np.any(near) else 0.0


def choose_level(parts: list[tuple[np.ndarray, float, float]], bpms: np.ndarray,
                 levels: tuple[float, ...] = RATIOS) -> LevelChoice:
    """The tempo ratio that best explains every part ``(tempogram strength, tracked bpm, weight)``.

    A song keeps one ratio for all its tempo segments; each segment's score is weighted by its length.
    """
    scores = {}
    total = sum(w for _, _, w in parts) or 1.0
    for f in levels:
        s = 0.0
        for strength, bpm, w in parts:
            s += w / total * (np.log(max(level_strength(strength, bpms, bpm * f), 1e-6)) + _log_prior(bpm * f))
        scores[f] = float(s)
    order = sorted(scores, key=scores.__getitem__, reverse=True)
    margin = scores[order[0]] - scores[order[1]] if len(order) > 1 else float("inf")
    return LevelChoice(order[0], float(margin), scores)


def refine_bpm(env: np.ndarray, fps: float, bpm: float) -> float:
    """The tempo near ``bpm`` (within ``SEARCH``) where the envelope's harmonic spectrum peaks.

    The spectrum is the zero-padded FFT of the mean-removed envelope, its magnitude read (linearly
    interpolated) at the fundamental and ``HARMONICS - 1`` harmonics of each trial tempo.
    """
    e = env - env.mean()
    n = 1 << int(np.ceil(np.log2(max(16, PAD * e.shape[0]))))
    mag = np.abs(np.fft.rfft(e, n))
    bin_hz = fps / n
    step = 60.0 * bin_hz / HARMONICS / 2  # half a bin at the top harmonic
    trial = np.arange(bpm * (1 - SEARCH), bpm * (1 + SEARCH), step)
    total = np.zeros(trial.shape[0])
    for h in range(1, HARMONICS + 1):
        pos = trial / 60.0 * h / bin_hz
        total += np.interp(pos, np.arange(mag.shape[0]), mag)
    return float(trial[int(np.argmax(total))])


def comb_phase(env: np.ndarray, fps: float, period: float, lo: float, hi: float) -> float:
    """Seconds (mod one beat) where the envelope, summed on the grid of ``period`` over ``[lo, hi]``, peaks."""
    frames = np.arange(env.shape[0])
    k = np.arange(int(lo / period), int(hi / period) + 1)
    best, where = -np.inf, 0.0
    for phase in np.arange(0.0, period, 0.5 / fps):
        t = phase + period * k
        value = float(np.mean(np.interp(t * fps, frames, env)))
        if value > best:
            best, where = value, phase
    return where


def beat_phase(on: np.ndarray, off: np.ndarray, scatter: tuple[float, float] | None = None) -> PhaseChoice:
    """On the beat or on the half-beat: the log ratio of the attack strengths measured at each, plus (when given)
    the log ratio of the timing scatter of the attacks each grid measured, ``(on, off)``, floored at
    ``SCATTER_FLOOR_S``: the beat is where the music is louder and keeps time more tightly."""
    a, b = float(np.mean(on)) + 1e-12, float(np.mean(off)) + 1e-12
    score = float(np.log(a / b))
    if scatter is not None:
        score += float(np.log(max(scatter[1], SCATTER_FLOOR_S) / max(scatter[0], SCATTER_FLOOR_S)))
    return PhaseChoice(score < 0, abs(score))
