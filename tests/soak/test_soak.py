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
    """Two minutes of song time, three songs cut at 40 s each on the simple stage, at 4 fps: runs by default."""
    figures = run_soak(120.0, tmp_path, play_cap_s=40.0, fps=4.0, stage="simple")
    assert figures.plays >= 3
    _check(figures, heap_per_min=1 * MIB, rss_per_min=8 * MIB)


@pytest.mark.soak
def test_thirty_minute_soak(tmp_path: Path) -> None:
    """Thirty minutes of song time, whole songs back to back (run with --soak)."""
    figures = run_soak(30 * 60.0, tmp_path)
    assert figures.song_s >= 30 * 60
    _check(figures, heap_per_min=64 * 1024, rss_per_min=1 * MIB)


def test_soak_in_the_callers_window(tmp_path: Path) -> None:
    """The bench's way: the soak plays in the window it is given, leaves it open and balances its GL objects."""
    from game.render.window import Window

    window = Window.create(size=(64, 64), title="soak-in-window", headless=True, vsync=False)
    try:
        kept = window.ctx.buffer(b"\0" * 64)  # made before the soak: not the soak's to release
        figures = run_soak(12.0, tmp_path, play_cap_s=6.0, fps=4.0, window=window)
        assert not window.closed and figures.plays == 2 and kept in window.ctx.live_objects()
        created, released = figures.created_released()
        assert created == released > 0 and figures.live_after_release == 0
        record = figures.record()
        assert record["gl_created"] == created and 0.2 <= record["song_minutes"] <= 0.25
    finally:
        window.close()
