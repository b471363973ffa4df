"""Timing accuracy: judgment error of scripted input, and the audio clock against the played sample position.

Judgment: each bundled chart is played by the autoplay source (presses exactly at note times) through a
PlaySession polled at several frame rates; every tap offset should be zero beyond float rounding, and the
judgments must not depend on the frame rate. Clock: ``simulate_audio_clock`` runs the AudioClock filter
against a model of pygame's ``get_pos`` over a 10-minute song.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from game.audio.clock import simulate_audio_clock
from game.input.autoplay import AutoplaySource
from game.paths import BUNDLED_SONGS
from game.play import PlaySession, TimingWindows

FRAME_RATES = (30.0, 60.0, 144.0, 1000.0)


def _play(chart: Any, fps: float) -> list:
    """Every judgment of an autoplayed chart with input polled once per frame at ``fps``."""
    source = AutoplaySource(chart.notes)
    session = PlaySession(chart.notes, TimingWindows.stepmania())
    end = float(np.max(chart.notes.end_time)) + 1.0 if len(chart.notes) else 0.0
    judged = []
    for frame in range(int(end * fps) + 2):
        now = frame / fps
        judged += session.feed(source.poll(now))
        judged += session.advance(now)
    return [event for _, event in judged]


def judgment_error(songs_dir: Path = BUNDLED_SONGS, limit: int = 3) -> dict[str, Any]:
    """Largest |tap offset| of autoplay over up to ``limit`` bundled charts, and frame-rate independence."""
    from game.chart.library import scan_songs

    songs, _ = scan_songs([songs_dir])
    charts = [(song.name, chart) for song in sorted(songs, key=lambda s: s.name) for chart in song.charts][:limit]
    worst, taps, same = 0.0, 0, True
    start = time.perf_counter()
    for _, chart in charts:
        runs = [_play(chart, fps) for fps in FRAME_RATES]
        offsets = [e.offset for e in runs[0] if e.offset is not None]
        taps += len(offsets)
        worst = max([worst, *(abs(o) for o in offsets)])
        keys = [[(e.note_index, int(e.judgment), e.offset) for e in run] for run in runs]
        same &= all(k == keys[0] for k in keys)
    return {"charts": [f"{name} {chart.difficulty}" for name, chart in charts], "taps": taps,
            "max_abs_offset_s": worst, "frame_rates": list(FRAME_RATES), "frame_rate_independent": bool(same),
            "seconds": time.perf_counter() - start}


def audio_clock(duration_s: float = 600.0) -> dict[str, Any]:
    """The audio clock's deviation from the played position over a simulated song."""
    start = time.perf_counter()
    stats = simulate_audio_clock(duration_s)
    return {"duration_s": duration_s, "max_abs_ms": stats.max_abs_ms, "p99_abs_ms": stats.p99_abs_ms,
            "mean_ms": stats.mean_ms, "max_slew_ms": stats.max_slew_ms, "monotonic": stats.monotonic,
            "samples": stats.samples, "fitted_rate": stats.fitted_rate, "seconds": time.perf_counter() - start}
