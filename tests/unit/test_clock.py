"""The manual frame clock and the audio clock filter (simulated device, no audio needed)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from game.audio.clock import AudioClock, simulate_audio_clock
from game.clock import ManualClock

FRAME = 1 / 60


def feed(clock: AudioClock, t0: float, t1: float, raw: callable) -> list[float]:
    """Observe ``raw(mono)`` (whole ms, like get_pos) and read the clock every frame from t0 to t1."""
    out = []
    for m in np.arange(t0, t1, FRAME):
        clock.observe(m, math.floor(raw(m) * 1000) / 1000)
        out.append(clock.now(m))
    return out


def test_manual_clock_counts_frames_exactly() -> None:
    clock = ManualClock(60, start=-2.0)
    assert clock.now() == -2.0
    for _ in range(60 * 600):
        clock.step()
    assert clock.now() == -2.0 + 36000 / 60 == 598.0
    assert clock.step(30) == 598.5
    with pytest.raises(ValueError, match="fps"):
        ManualClock(0)


def test_ten_minute_song_stays_within_two_ms() -> None:
    stats = simulate_audio_clock(600.0, rate=1.02)
    assert stats.samples > 35000
    assert stats.max_abs_ms < 2.0, stats
    assert stats.monotonic
    assert stats.max_slew_ms < 0.5, stats
    assert stats.fitted_rate == pytest.approx(1.02, abs=5e-4)


@pytest.mark.parametrize("kw", [{"rate": 0.98}, {"rate": 1.04, "buffer_frames": 512}, {"frame_hz": 30.0},
                                {"frame_hz": 144.0, "buffer_frames": 2048}])
def test_other_devices_and_frame_rates(kw: dict) -> None:
    stats = simulate_audio_clock(60.0, **kw)
    assert stats.max_abs_ms < 2.0 and stats.monotonic, stats


def test_latency_and_user_offset_are_subtracted() -> None:
    # Positive user offset = notes later: the song time runs behind the audio.
    clock = AudioClock(latency_s=0.02, user_offset_ms=10.0)
    clock.reset(100.0, 5.0)
    assert clock.now(100.0) == pytest.approx(5.0 - 0.02 - 0.010)
    clock.user_offset_ms = -10.0
    assert clock.now(100.0) == pytest.approx(5.0 - 0.02 + 0.010)


def test_without_observations_it_runs_on_the_monotonic_clock() -> None:
    clock = AudioClock()
    clock.reset(50.0, 0.0)
    assert clock.now(50.0) == 0.0
    assert clock.now(52.5) == pytest.approx(2.5)


def test_after_the_music_ends_it_extrapolates_at_the_fitted_rate() -> None:
    clock = AudioClock()
    clock.reset(0.0, 0.0)
    feed(clock, 0.0, 5.0, lambda m: 1.02 * m)
    assert clock.rate == pytest.approx(1.02, abs=1e-3)
    assert clock.now(8.0) == pytest.approx(1.02 * 8.0, abs=0.005)


def test_pause_freezes_and_resume_continues_smoothly() -> None:
    clock = AudioClock()
    clock.reset(0.0, 0.0)
    before = feed(clock, 0.0, 3.0, lambda m: m)
    clock.pause(3.0)
    frozen = clock.now(3.0)
    assert frozen == pytest.approx(3.0, abs=0.002)
    clock.observe(4.0, 3.0)  # ignored while paused
    assert clock.now(5.0) == frozen and clock.paused
    clock.resume(10.0)
    after = feed(clock, 10.0, 12.0, lambda m: 3.0 + (m - 10.0))  # the device resumes where it stopped
    trace = np.array(before + [frozen] + after)
    assert np.all(np.diff(trace) >= 0)
    assert np.abs(np.diff(after) - FRAME).max() < 0.002  # no jump on resume
    assert after[-1] == pytest.approx(3.0 + 2.0 - FRAME, abs=0.002)


def test_seek_by_reset_jumps_and_keeps_the_learned_rate() -> None:
    clock = AudioClock()
    clock.reset(0.0, 0.0)
    feed(clock, 0.0, 3.0, lambda m: 1.03 * m)
    clock.reset(3.0, 60.0)
    assert clock.rate == pytest.approx(1.03, abs=1e-3)
    assert clock.now(3.0) == 60.0
    out = feed(clock, 3.0, 4.0, lambda m: 60.0 + 1.03 * (m - 3.0))
    assert out[-1] == pytest.approx(60.0 + 1.03 * (1.0 - FRAME), abs=0.002)


def test_unannounced_jumps_resync_but_never_go_backwards() -> None:
    clock = AudioClock()
    clock.reset(0.0, 0.0)
    a = feed(clock, 0.0, 2.0, lambda m: m)
    b = feed(clock, 2.0, 3.0, lambda m: m + 1.0)  # the stream skipped a second ahead
    assert b[2] == pytest.approx(2.0 + 2 * FRAME, abs=0.003)  # not believed at once ...
    assert b[10] == pytest.approx(3.0 + 10 * FRAME, abs=0.003)  # ... but once it persists
    c = feed(clock, 3.0, 6.0, lambda m: m - 1.0)  # ... and came back behind (a stall)
    assert c[60] == pytest.approx(c[10], abs=1e-9)  # the clock waits for the audio ...
    trace = np.array(a + b + c)
    assert np.all(np.diff(trace) >= 0)
    assert c[-1] == pytest.approx(6.0 - 1.0 - FRAME, abs=0.003)  # ... then follows it again


def test_a_stray_reading_changes_nothing() -> None:
    clock = AudioClock()
    clock.reset(0.0, 0.0)
    feed(clock, 0.0, 2.0, lambda m: m)
    clock.observe(2.0, 2.5)
    out = feed(clock, 2.0 + FRAME, 3.0, lambda m: m)
    assert np.abs(np.diff(out) - FRAME).max() < 1e-3


def test_output_is_smooth_while_the_fit_corrects() -> None:
    clock = AudioClock()
    clock.reset(0.0, 0.0)
    feed(clock, 0.0, 2.0, lambda m: m)
    out = feed(clock, 2.0, 4.0, lambda m: m + 0.03)  # a 30 ms step: below the resync threshold
    steps = np.diff(out)
    assert np.all(steps >= FRAME * 0.9) and np.all(steps <= FRAME * 1.1), (steps.min(), steps.max())
    assert out[-1] == pytest.approx(4.0 - FRAME + 0.03, abs=0.002)
