"""Soak: the headless demo songs back to back in one process; memory and GL objects stay bounded."""

from __future__ import annotations

from pathlib import Path

import pytest

from game.bench.soak import MIB, run_soak


def _check(figures, heap_per_min: float, rss_per_min: float) -> None:
    print(figures.summary())
    assert max(figures.text_cache) <= figures.text_cache_max
    assert len(set(figures.live_gl)) == 1, f"GL objects left alive differ between plays: {figures.live_gl}"
    assert figures.live_after_release == 0
    for kind, counts in figures.gl_stats.items():
        assert counts["created"] == counts["released"], f"{kind}: {counts}"
    assert figures.per_minute(figures.heap) < heap_per_min
    assert figures.per_minute(figures.rss) < rss_per_min


def test_short_soak(tmp_path: Path) -> None:
    """Two minutes of song time, three songs cut at 40 s each, at 4 fps: runs by default."""
    figures = run_soak(120.0, tmp_path, play_cap_s=40.0, fps=4.0)
    assert figures.plays >= 3
    _check(figures, heap_per_min=1 * MIB, rss_per_min=8 * MIB)


@pytest.mark.soak
def test_thirty_minute_soak(tmp_path: Path) -> None:
    """Thirty minutes of song time, whole songs back to back (run with --soak)."""
    figures = run_soak(30 * 60.0, tmp_path)
    assert figures.song_s >= 30 * 60
    _check(figures, heap_per_min=64 * 1024, rss_per_min=1 * MIB)
