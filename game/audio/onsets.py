"""Onsets: librosa's spectral-flux envelope (coarse, for beat tracking) and attack starts to the sample.

librosa's envelope peaks 20-35 ms after a drum is struck (centred STFT frames and the flux's lag), so
beats tracked on it lag the music. :func:`attack_times` finds where the sound actually starts: on the
raw samples' first difference (a pre-emphasis that keeps broadband attacks and mutes the ripple of bass
and pads), a causal 1 ms RMS envelope, its steepest rise near each candidate, and the first sample
where the envelope passes 30 % of that rise. A causal window puts the crossing within ~0.1 ms of the
true start of a step-like attack.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["ANALYSIS_SR", "Attacks", "attack_times", "onset_envelope"]

ANALYSIS_SR = 22050  # librosa works on this rate; attacks are found on the file's own rate
RMS_WINDOW_S = 0.001
RISE_S = 0.002
PEAK_S = 0.004  # the peak is looked for this long after the steepest rise
VALLEY_S = 0.004  # the level before the attack is the minimum over this long before the rise
THRESHOLD = 0.3  # the attack starts where the envelope passes this fraction of its rise
_CHUNK = 256  # candidates processed at once (bounds memory)


class Attacks(NamedTuple):
    """One attack per candidate: its start (seconds) and its rise in linear amplitude (0 if none)."""

    times: np.ndarray
    strength: np.ndarray


def onset_envelope(samples: np.ndarray, sr: int, hop: int) -> tuple[np.ndarray, float]:
    """librosa's onset-strength envelope at ``ANALYSIS_SR`` and ``hop``; returns it and its frame rate."""
    import librosa  # imported here: ~1 s, and only analysis needs it
    import soxr

    y = samples if sr == ANALYSIS_SR else soxr.resample(samples, sr, ANALYSIS_SR)
    env = librosa.onset.onset_strength(y=np.ascontiguousarray(y, dtype=np.float32), sr=ANALYSIS_SR, hop_length=hop)
    return env.astype(np.float64), ANALYSIS_SR / hop


def attack_times(samples: np.ndarray, sr: int, centers: np.ndarray, before: float, after: float) -> Attacks:
    """The strongest attack within ``[c - before, c + after]`` of each candidate time ``c`` (seconds)."""
    centers = np.asarray(centers, dtype=np.float64)
    times = np.array(centers, copy=True)
    strength = np.zeros(centers.shape[0])
    w = max(1, int(round(RMS_WINDOW_S * sr)))
    step = max(1, sr // 4000)  # envelope every ~0.25 ms
    lo, hi = int(round(before * sr)), int(round(after * sr))
    offsets = np.arange(-lo - w - 1, hi + 1)
    for start in range(0, centers.shape[0], _CHUNK):
        c = np.round(centers[start:start + _CHUNK] * sr).astype(np.int64)
        idx = c[:, None] + offsets[None, :]
        valid = (idx >= 0) & (idx < samples.shape[0])
        x = np.where(valid, samples[np.clip(idx, 0, samples.shape[0] - 1)], 0.0).astype(np.float64)
        x = np.diff(x, axis=1)  # pre-emphasis: attacks are broadband, bass and pads are not
        cs = np.cumsum(x * x, axis=1)
        env = np.sqrt(np.maximum(cs[:, w:] - cs[:, :-w], 0.0) / w)[:, ::step]  # env[:, j]: window ending there
        t0 = (c - lo) / sr  # time of env[:, 0] (the end of its window)
        t, s = _attacks_in(env, step / sr)
        times[start:start + _CHUNK] = t0 + t
        strength[start:start + _CHUNK] = s
    return Attacks(times, strength)


def _attacks_in(env: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Attack start (seconds from the row's start) and rise of each envelope row."""
    n = env.shape[1]
    r = max(1, int(round(RISE_S / dt)))
    p, v = max(1, int(round(PEAK_S / dt))), max(1, int(round(VALLEY_S / dt)))
    rise = np.full(env.shape, -np.inf)
    rise[:, : n - r] = env[:, r:] - env[:, : n - r]
    steep = np.argmax(rise, axis=1)
    times = np.empty(env.shape[0])
    strength = np.empty(env.shape[0])
    for i, k in enumerate(steep.tolist()):
        row = env[i]
        a = max(0, k - v)
        valley = a + int(np.argmin(row[a: k + 1]))
        peak = float(row[k: min(n, k + r + p)].max())
        pre = float(row[valley])
        above = np.flatnonzero(row[valley: k + r + 1] >= pre + THRESHOLD * (peak - pre))
        j = valley + (int(above[0]) if above.size else k - valley)
        if 0 < j < n:  # sub-sample: interpolate the crossing between j - 1 and j
            level = pre + THRESHOLD * (peak - pre)
            lo_v, hi_v = row[j - 1], row[j]
            frac = (level - lo_v) / (hi_v - lo_v) if hi_v > lo_v else 1.0
            times[i] = (j - 1 + min(max(frac, 0.0), 1.0)) * dt
        else:
            times[i] = j * dt
        strength[i] = peak - pre
    return times, strength
