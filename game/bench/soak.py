"""Play the demo songs back to back in one process on a manual clock and measure what grows.

Each play is a real GameplayScreen in one App with its stage (the song's or the default), autoplay input,
and its score entered in a ScoreBook (replay written). Between plays: Python heap (tracemalloc), RSS and the
RenderContext's live GL objects. Used by the bench's ``soak`` section and tests/soak.
"""

from __future__ import annotations

import itertools
import os
import tracemalloc
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from game.render.window import Window

MIB = 2**20


def rss_bytes() -> int:
    """Resident set size of this process (Linux /proc)."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE")


@dataclass
class SoakFigures:
    """What one soak run measured; growth is counted from the end of the first (warm-up) play."""

    plays: int = 0
    song_s: float = 0.0
    heap: list[int] = field(default_factory=list)  # tracemalloc current bytes after each play
    rss: list[int] = field(default_factory=list)
    live_gl: list[int] = field(default_factory=list)  # live GL objects after each play, cached text aside
    text_cache: list[int] = field(default_factory=list)  # textures in the text renderer's LRU cache
    text_cache_max: int = 0  # its capacity
    gl_stats: dict[str, dict[str, int]] = field(default_factory=dict)  # made and released during the soak
    live_after_release: int = 0
    first_play_s: float = 0.0  # song time at the end of the warm-up play

    def per_minute(self, series: list[int]) -> float:
        """Growth in bytes per song-minute after the warm-up play."""
        minutes = (self.song_s - self.first_play_s) / 60.0
        return (series[-1] - series[0]) / minutes if minutes > 0 else 0.0

    def created_released(self) -> tuple[int, int]:
        """GL objects created and released during the soak, all kinds together."""
        return (sum(k["created"] for k in self.gl_stats.values()),
                sum(k["released"] for k in self.gl_stats.values()))

    def record(self) -> dict[str, Any]:
        """The figures as one bench record (MiB, KiB per song-minute)."""
        created, released = self.created_released()
        return {"plays": self.plays, "song_minutes": round(self.song_s / 60, 2),
                "heap_start_mib": self.heap[0] / MIB, "heap_end_mib": self.heap[-1] / MIB,
                "heap_kib_per_song_min": self.per_minute(self.heap) / 1024,
                "rss_start_mib": self.rss[0] / MIB, "rss_end_mib": self.rss[-1] / MIB,
                "rss_kib_per_song_min": self.per_minute(self.rss) / 1024,
                "gl_live_per_play": sorted(set(self.live_gl)), "text_cache_peak": max(self.text_cache),
                "text_cache_max": self.text_cache_max, "gl_created": created, "gl_released": released,
                "live_after_release": self.live_after_release}

    def summary(self) -> str:
        created, released = self.created_released()
        return (f"{self.plays} plays, {self.song_s / 60:.1f} song-minutes; heap {self.heap[0] / MIB:.2f} -> "
                f"{self.heap[-1] / MIB:.2f} MiB ({self.per_minute(self.heap) / 1024:+.1f} KiB/song-min); RSS "
                f"{self.rss[0] / MIB:.1f} -> {self.rss[-1] / MIB:.1f} MiB "
                f"({self.per_minute(self.rss) / 1024:+.1f} KiB/song-min); "
                f"GL live per play {sorted(set(self.live_gl))} + text cache up to {max(self.text_cache)}, "
                f"created {created} released {released}, live after release {self.live_after_release}")


def _stats_delta(after: dict[str, dict[str, int]], before: dict[str, dict[str, int]]) -> dict[str, dict[str, int]]:
    zero = {"created": 0, "released": 0}
    return {kind: {key: counts[key] - before.get(kind, zero)[key] for key in zero} for kind, counts in after.items()}


def run_soak(song_seconds: float, tmp: Path, play_cap_s: float | None = None, fps: float = 10.0,
             size: tuple[int, int] = (160, 90), window: Window | None = None,
             stage: str | None = None) -> SoakFigures:
    """Play songs until ``song_seconds`` of song time have passed (each play cut at ``play_cap_s``).

    Each song plays on its own stage, or on ``stage`` for all: a short soak repeats one stage, so that what
    grows after the warm-up play is a leak, not the first load of another stage.

    Runs in ``window`` when given (pygame has one display), else in a headless window of ``size`` opened and
    closed here. Raises RuntimeError when a play does not finish or its score cannot be saved.
    """
    from game.app import App
    from game.chart.library import scan_songs
    from game.clock import FrameSongClock, ManualClock
    from game.config import Settings
    from game.input.autoplay import AutoplaySource
    from game.paths import BUNDLED_SONGS
    from game.plays import build_play
    from game.render.window import Window
    from game.scores import ScoreBook
    from game.screens.gameplay import GameplayScreen
    from game.services import Services, UserDirs

    songs, _ = scan_songs([BUNDLED_SONGS])
    plays = itertools.cycle([(song, chart) for chart_index in range(3) for song in songs
                             for chart in song.charts[chart_index:chart_index + 1]])
    dirs = UserDirs(tmp / "config", tmp / "data")
    book = ScoreBook.load(dirs)
    figures = SoakFigures()
    own = window is None
    if window is None:
        window = Window.create(size=size, title="cam2dance-soak", headless=True, vsync=False)
    ctx = window.ctx
    try:
        live_before, stats_before = len(ctx.live_objects()), ctx.stats()
        manual = ManualClock(fps)
        app = App(window=window, clock=manual, services=Services(settings=Settings(), dirs=dirs), step=manual.step)
        figures.text_cache_max = app.frame.text.max_entries
        tracemalloc.start(1)
        try:
            while figures.song_s < song_seconds:
                song, chart = next(plays)
                setup = build_play(song, chart, app.settings, FrameSongClock(manual), [AutoplaySource(chart.notes)],
                                   stage=stage or song.stage or "simple")
                reports: list[dict] = []
                screen = GameplayScreen(setup, lambda r, out=reports: (out.extend(r), app.pop()))

                def cut(app_: App, index: int, screen: GameplayScreen = screen) -> None:
                    if play_cap_s is not None and not screen.done and screen.t - screen.start_s >= play_cap_s:
                        screen.finish()

                app.frame_hook = cut
                app.running = True
                app.push(screen)
                app.run()
                if not reports:
                    raise RuntimeError(f"{song.title}: the play did not finish")
                book.add(song, chart, reports[0], setup.events)
                figures.plays += 1
                figures.song_s += screen.t - screen.start_s
                if figures.plays == 1:
                    figures.first_play_s = figures.song_s
                figures.heap.append(tracemalloc.get_traced_memory()[0])
                figures.rss.append(rss_bytes())
                figures.text_cache.append(len(app.frame.text))  # bounded by its max_entries, released on eviction
                figures.live_gl.append(len(ctx.live_objects()) - live_before - figures.text_cache[-1])
        finally:
            tracemalloc.stop()
            app.release()
            figures.gl_stats = _stats_delta(ctx.stats(), stats_before)
            figures.live_after_release = len(ctx.live_objects()) - live_before
    finally:
        if own:
            window.close()
    if book.warnings:
        raise RuntimeError(f"the scores could not be kept: {'; '.join(book.warnings)}")
    return figures
