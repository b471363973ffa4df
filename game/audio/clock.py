"""The audio clock filter: smooth song time from the positions the audio device reports.

The clock protocol and the plain clocks (the manual frame clock of tests and headless runs) are in
``game.clock``; ``game.audio.music.AudioSongClock`` runs this filter behind that protocol.

:class:`AudioClock` turns the playback position that the audio library reports
into a smooth song time. Raw positions are poor on their own: pygame's
``get_pos`` is whole milliseconds, moves in buffer-sized steps between which it
interpolates with a millisecond tick counter, leads the sound that is heard by
the output buffer, and the device clock drifts against the CPU's monotonic
clock (measured here: the SDL dummy driver runs ~4% fast with 512-frame buffers).

The filter, pure and testable without audio: keep the observations
``(monotonic time, raw position)`` of the last ``window_s`` seconds and fit a
least-squares line ``pos = p0 + rate * (mono - m0)`` through them; the slope
tracks drift, the averaging removes quantisation and jitter. The learned rate is
kept across seeks and pauses (it belongs to the device); until the window spans
``rate_span_s`` only the offset is fitted. The output runs at the fitted rate and
closes any gap to the line exponentially (time constant ``tau_s``), so fit
updates never show as jumps, and it never goes backwards.

Readings that miss the line by more than ``resync_s`` are held back; if they
keep missing it for ``confirm_s`` (an underrun stalled the stream, a seek the
clock was not told of) the window restarts from them: the output then jumps
forward, or slows down (down to standing still) until the audio catches up.
A single stray reading, or a driver that delivers in bursts, changes nothing.

Output song time = fitted raw position - ``latency_s`` - ``user_offset_ms``/1000.
Offset convention: a positive user offset makes notes later (the song time runs
behind the audio), which is what a player whose sound reaches them late needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# pygame's get_pos truncates the milliseconds handed to the device, so on average it reads 0.5 ms low.
GET_POS_TRUNCATION_S = 0.0005


class AudioClock:
    """Smooth, drift-tracking song time from raw audio positions (see the module docstring)."""

    _CAPACITY = 4096  # observation ring size; far more than ``window_s`` holds at any sane poll rate

    def __init__(
        self,
        *,
        latency_s: float = 0.0,
        user_offset_ms: float = 0.0,
        window_s: float = 1.5,
        rate_span_s: float = 0.5,
        tau_s: float = 0.1,
        resync_s: float = 0.05,
        confirm_s: float = 0.1,
    ) -> None:
        self.latency_s = latency_s
        self.user_offset_ms = user_offset_ms
        self.window_s = window_s
        self.rate_span_s = rate_span_s
        self.tau_s = tau_s
        self.resync_s = resync_s
        self.confirm_s = confirm_s
        self._x = np.empty(self._CAPACITY)  # monotonic times
        self._y = np.empty(self._CAPACITY)  # raw positions
        self._lo = self._hi = 0  # live observations are [_lo, _hi)
        self._off_line: list[tuple[float, float]] = []  # readings held back for missing the line
        self._rate = 1.0  # device rate against the monotonic clock, learned
        self._paused = False
        self._frozen = 0.0  # the output while paused
        self._line = (0.0, 0.0, 1.0)  # (m0, p0, rate): pos = p0 + rate * (mono - m0)
        self._out: float | None = None  # last smoothed raw position, None until the first read
        self._out_t = 0.0
        self.reset(0.0, 0.0)

    @property
    def rate(self) -> float:
        """The fitted device rate (audio seconds per monotonic second)."""
        return self._rate

    @property
    def paused(self) -> bool:
        """Whether the output is frozen by :meth:`pause`."""
        return self._paused

    def reset(self, mono_t: float, pos_s: float = 0.0) -> None:
        """Start over at raw position ``pos_s`` at ``mono_t`` (a seek, a new song); keeps the learned rate."""
        self._lo = self._hi = 0
        self._off_line.clear()
        self._line = (mono_t, pos_s, self._rate)
        self._out = None
        self._out_t = mono_t
        self._paused = False

    def pause(self, mono_t: float) -> None:
        """Freeze the output at its value at ``mono_t``; observations are ignored until :meth:`resume`."""
        if not self._paused:
            self._frozen = self._advance(mono_t)
            self._paused = True

    def resume(self, mono_t: float) -> None:
        """Run on from the frozen value at ``mono_t``."""
        if self._paused:
            self.reset(mono_t, self._frozen)
            self._out = self._frozen

    def observe(self, mono_t: float, raw_pos_s: float) -> None:
        """Add one raw position reading (seconds) taken at monotonic time ``mono_t``."""
        if self._paused or not math.isfinite(raw_pos_s):
            return
        if self._hi > self._lo and abs(raw_pos_s - self._predict(mono_t)) > self.resync_s:
            self._off_line.append((mono_t, raw_pos_s))
            if mono_t - self._off_line[0][0] < self.confirm_s:
                return
            self._lo = self._hi  # confirmed: the old readings describe another timeline
            for m, raw in self._off_line[:-1]:
                self._push(m, raw)
        self._off_line.clear()
        self._push(mono_t, raw_pos_s)
        self._fit()

    def position(self, mono_t: float) -> float:
        """The smoothed raw position at ``mono_t``, before latency and offset are taken off."""
        return self._frozen if self._paused else self._advance(mono_t)

    def now(self, mono_t: float) -> float:
        """Song time at monotonic time ``mono_t``: non-decreasing and smooth between resets."""
        return self.position(mono_t) - self.latency_s - self.user_offset_ms / 1000.0

    def _push(self, mono_t: float, raw_pos_s: float) -> None:
        """Append a reading to the window and drop those older than ``window_s``."""
        if self._hi == self._CAPACITY:
            keep = min(self._hi - self._lo, self._CAPACITY // 2)
            self._x[:keep] = self._x[self._hi - keep : self._hi]
            self._y[:keep] = self._y[self._hi - keep : self._hi]
            self._lo, self._hi = 0, keep
        self._x[self._hi] = mono_t
        self._y[self._hi] = raw_pos_s
        self._hi += 1
        self._lo += int(np.searchsorted(self._x[self._lo : self._hi], mono_t - self.window_s))

    def _predict(self, mono_t: float) -> float:
        m0, p0, rate = self._line
        return p0 + rate * (mono_t - m0)

    def _fit(self) -> None:
        """Refit the line through the live observations."""
        x = self._x[self._lo : self._hi]
        y = self._y[self._lo : self._hi]
        xm, ym = float(x.mean()), float(y.mean())
        if x[-1] - x[0] >= self.rate_span_s:
            dx = x - xm
            rate = float(dx @ (y - ym)) / float(dx @ dx)
            # A slope this far from 1 is a stall or a glitch, not drift: keep the last good rate.
            if 0.8 < rate < 1.25:
                self._rate = rate
        self._line = (xm, ym, self._rate)

    def _advance(self, mono_t: float) -> float:
        """Move the smoothed raw position to ``mono_t`` and return it."""
        target = self._predict(mono_t)
        if self._out is None:
            out = target
        else:
            dt = max(mono_t - self._out_t, 0.0)
            expected = self._out + dt * self._rate
            err = target - expected
            # Far behind: jump. Otherwise close the gap exponentially; never step back.
            out = target if err > self.resync_s else expected + err * min(1.0, dt / self.tau_s)
            out = max(out, self._out)
        self._out = out
        self._out_t = max(mono_t, self._out_t)
        return out


@dataclass(frozen=True)
class ClockSimStats:
    """How far a simulated :class:`AudioClock` strayed from the position actually played (after warm-up)."""

    max_abs_ms: float
    p99_abs_ms: float
    mean_ms: float  # signed: positive means the clock runs ahead of the sound
    max_slew_ms: float  # largest per-call step minus what the played position moved
    monotonic: bool
    samples: int
    fitted_rate: float


def simulate_audio_clock(
    duration_s: float = 600.0,
    *,
    rate: float = 1.02,
    frequency: int = 44100,
    buffer_frames: int = 1024,
    frame_hz: float = 60.0,
    callback_delay_s: float = 0.0005,
    frame_jitter_s: float = 0.002,
    warmup_s: float = 2.0,
    seed: int = 0,
) -> ClockSimStats:
    """Run an AudioClock against a model of pygame's ``get_pos`` and measure its error.

    The model: the device plays ``rate`` audio seconds per monotonic second. Each
    time it needs a buffer the mixer callback runs, late by an exponential delay
    (mean ``callback_delay_s``), and counts the buffer as handed; ``get_pos`` =
    handed milliseconds (truncated) + millisecond ticks since the last callback.
    Frames read the clock at ``frame_hz`` with Gaussian jitter. The clock's
    latency is one buffer (less the truncation bias), so its output should match the played position.
    """
    rng = np.random.default_rng(seed)
    buf_s = buffer_frames / frequency
    n_cb = int(duration_s * rate / buf_s) + 2
    cb_t = np.arange(n_cb) * buf_s / rate + rng.exponential(callback_delay_s, n_cb)
    cb_t = np.maximum.accumulate(cb_t)
    handed_ms = np.floor(1000.0 * (np.arange(n_cb) + 1) * buffer_frames / frequency)
    tick_phase = rng.uniform(0.0, 0.001)

    def ticks(t: np.ndarray) -> np.ndarray:
        return np.floor(1000.0 * (t + tick_phase))  # SDL_GetTicks: whole milliseconds

    frames = np.arange(1, int(duration_s * frame_hz)) / frame_hz
    frames = np.sort(frames + rng.normal(0.0, frame_jitter_s, frames.size))
    frames = frames[frames > cb_t[0]]
    k = np.searchsorted(cb_t, frames, side="right") - 1
    raw = (handed_ms[k] + ticks(frames) - ticks(cb_t[k])) / 1000.0
    played = rate * frames

    clock = AudioClock(latency_s=buf_s - GET_POS_TRUNCATION_S)
    clock.reset(0.0, 0.0)
    out = np.empty(frames.size)
    for i in range(frames.size):
        clock.observe(frames[i], raw[i])
        out[i] = clock.now(frames[i])
    late = frames >= warmup_s
    dev = (out - played)[late]
    steps = np.diff(out)[late[1:]] - np.diff(played)[late[1:]]
    return ClockSimStats(
        max_abs_ms=float(np.abs(dev).max() * 1000),
        p99_abs_ms=float(np.percentile(np.abs(dev), 99) * 1000),
        mean_ms=float(dev.mean() * 1000),
        max_slew_ms=float(np.abs(steps).max() * 1000),
        monotonic=bool(np.all(np.diff(out) >= 0)),
        samples=int(late.sum()),
        fitted_rate=clock.rate,
    )
