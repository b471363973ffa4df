"""The latency the player sees: the results histogram's figures are the report's, O moves the audio offset by
the play's mean (and saves it), and the live error bar draws each hit's tick."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygame

from game.app import App
from game.chart.library import scan_songs
from game.clock import ManualClock
from game.config import Settings, load_settings
from game.input.events import PanelEvent
from game.paths import BUNDLED_SONGS
from game.play import PlaySession
from game.play.presets import judge_preset
from game.screens.results import HISTOGRAM_SPAN_MS, ResultsScreen
from game.screens.timing_view import ErrorBar, histogram
from game.services import Services, UserDirs


def played_report(late_s: float) -> dict:
    """A play of the first bundled chart with every tap hit ``late_s`` late (+- a little)."""
    songs, _ = scan_songs([BUNDLED_SONGS])
    notes = songs[0].charts[0].notes
    session = PlaySession.for_preset([notes], judge_preset("stepmania"))
    rng = np.random.default_rng(3)
    events = []
    for t, panel in zip(notes.time, notes.panel, strict=True):
        hit = float(t) + late_s + float(rng.normal(0, 0.004))
        events += [PanelEvent(0, int(panel), True, hit), PanelEvent(0, int(panel), False, hit + 0.05)]
    session.feed(sorted(events, key=lambda e: e.t))
    session.advance(float(notes.time[-1]) + 5)
    return session.report(0)


def test_the_histogram_shows_the_reports_figures() -> None:
    report = played_report(0.012)
    hist = histogram(report["offsets_ms"], HISTOGRAM_SPAN_MS)
    stats = report["timing_error_ms"]
    assert hist.hits == len(report["offsets_ms"]) > 20
    assert abs(hist.mean_ms - stats["mean"]) < 1e-3 and abs(hist.std_ms - stats["std"]) < 1e-3
    assert hist.counts.sum() == hist.hits and hist.counts[len(hist.counts) // 2 + 1:].sum() > hist.hits * 0.9
    assert abs(hist.median_ms - float(np.median(report["offsets_ms"]))) < 1e-9


def test_o_applies_the_plays_mean_offset_and_saves_it(ctx, gl_window, tmp_path: Path) -> None:
    report = played_report(0.012)
    services = Services(settings=Settings(audio_offset_ms=-5.0), dirs=UserDirs(tmp_path / "c", tmp_path / "d"))
    manual = ManualClock(30.0)
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    screen = ResultsScreen("Song", "Easy", [report])
    frames: list[np.ndarray] = []

    def hook(app_: App, index: int) -> None:
        if index == 1:
            frames.append(gl_window.read_rgb())
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_o, mod=0))
        elif index == 3:
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_o, mod=0))  # once only
        elif index == 5:
            app_.quit()

    app.frame_hook = hook
    app.push(screen)
    app.run(max_frames=10)
    mean = report["timing_error_ms"]["mean"]
    assert abs(services.settings.audio_offset_ms - round(-5.0 + mean, 1)) < 1e-9
    saved, _ = load_settings(services.dirs.settings_file)
    assert saved.audio_offset_ms == services.settings.audio_offset_ms
    assert screen.offset_note.startswith("audio offset -5.0 -> ") and "late" in screen.offset_note
    assert frames and frames[0].std() > 5  # the screen drew (histogram, counts) before O
    app.release()


def test_the_error_bar_keeps_each_hit_once() -> None:
    bar = ErrorBar("ms", 0.18, 0.0225)
    bar.observe(1.0, 0.03)
    bar.observe(1.0, 0.03)  # the same judgment seen again next frame
    bar.observe(1.5, -0.01)
    bar.observe(None, None)
    assert list(bar.ticks) == [(1.0, 0.03), (1.5, -0.01)]
