"""Sync calibration: tap along to a steady beat; the mean tap error proposes the audio offset.

As StepMania's autosync does, the proposal is trusted only when the taps agree: at least ``MIN_TAPS`` taps
(after outliers beyond ``OUTLIER_SIGMA`` robust standard deviations from the median are dropped) whose spread is below
``MAX_STD_MS``. Offsets follow the clock's convention: positive = notes later, so a player who taps late
(hears the music late) needs a larger offset. Plain data, no GL.

StepMania's GlobalOffsetSeconds means the same shift with the opposite sign (``TimingData`` adds it to the
music time before finding the beat, so a negative one makes notes later): ``stepmania_global_offset_s``
converts. StepMania defaults to -0.008 s; the default here is 0, because the song clock already takes the
output buffer's latency off (``game.audio.music.AudioSongClock``), which StepMania's -8 ms stands in for
(docs/RULES.md, rule 8).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

MIN_TAPS = 16
MAX_STD_MS = 15.0
OUTLIER_SIGMA = 3.0
IQR_TO_SIGMA = 1 / 1.349  # a normal distribution's interquartile range, times this, is its sigma
MIN_SCALE_MS = 1.0  # the outlier test never gets narrower than this (identical taps have no spread)


def stepmania_global_offset_s(audio_offset_ms: float) -> float:
    """StepMania's GlobalOffsetSeconds for an audio offset in ms (positive = notes later): the same shift."""
    return 0.0 - audio_offset_ms / 1000.0  # 0.0 - x: no negative zero for an offset of 0


def audio_offset_ms(stepmania_global_offset: float) -> float:
    """The audio offset in ms that shifts the notes as StepMania's GlobalOffsetSeconds does."""
    return 0.0 - stepmania_global_offset * 1000.0


@dataclass(frozen=True)
class BeatTrack:
    """A steady beat: ``first_s`` is the first beat's time in the song, ``bpm`` its tempo."""

    bpm: float
    first_s: float
    length_s: float

    @property
    def period_s(self) -> float:
        return 60.0 / self.bpm

    def beats(self) -> np.ndarray:
        """Every beat time before the song's end."""
        count = int(np.ceil((self.length_s - self.first_s) / self.period_s - 1e-9))
        return self.first_s + np.arange(max(count, 0)) * self.period_s


def tap_errors_ms(taps_s: Sequence[float], beats_s: np.ndarray) -> np.ndarray:
    """Each tap's signed distance (ms) to the nearest beat: positive = the tap came after the beat."""
    taps = np.asarray(taps_s, dtype=np.float64)
    if taps.size == 0 or beats_s.size == 0:
        return np.zeros(0)
    nearest = beats_s[np.abs(taps[:, None] - beats_s[None, :]).argmin(axis=1)]
    return (taps - nearest) * 1000.0


@dataclass(frozen=True)
class Proposal:
    """What the taps say: the offset to add, how much they agree, and whether to trust them."""

    accepted: bool
    change_ms: float  # add this to the current audio offset
    mean_ms: float
    std_ms: float
    used: int  # taps kept
    outliers: int  # taps dropped as outliers
    reason: str  # one line for the player


def propose_offset(errors_ms: Sequence[float], min_taps: int = MIN_TAPS, max_std_ms: float = MAX_STD_MS,
                   sigma: float = OUTLIER_SIGMA) -> Proposal:
    """The offset change the tap errors propose; accepted only for enough taps with a small spread."""
    errors = np.asarray(errors_ms, dtype=np.float64)
    if errors.size == 0:
        return Proposal(False, 0.0, 0.0, 0.0, 0, 0, f"tap along: {min_taps} taps needed")
    # Robust centre and spread (median, interquartile range): a stumble must not widen its own test.
    q1, center, q3 = (float(q) for q in np.percentile(errors, [25, 50, 75]))
    scale = max(IQR_TO_SIGMA * (q3 - q1), MIN_SCALE_MS)
    kept = errors[np.abs(errors - center) <= sigma * scale]
    mean = float(kept.mean())
    std = float(kept.std(ddof=1)) if kept.size > 1 else 0.0
    outliers = int(errors.size - kept.size)
    if kept.size < min_taps:
        reason = f"{kept.size} of {min_taps} steady taps so far"
        return Proposal(False, mean, mean, std, int(kept.size), outliers, reason)
    if std >= max_std_ms:
        reason = f"taps too uneven (spread {std:.1f} ms, needs < {max_std_ms:g} ms): keep tapping steadily"
        return Proposal(False, mean, mean, std, int(kept.size), outliers, reason)
    reason = f"{kept.size} taps, mean {mean:+.1f} ms, spread {std:.1f} ms"
    return Proposal(True, mean, mean, std, int(kept.size), outliers, reason)
