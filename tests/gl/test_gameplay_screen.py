"""The gameplay screen in the real app loop: two players, keyboard events at their own times, drawing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygame
import pytest

from game.app import App
from game.audio.clock import ManualClock
from game.chart.library import scan_songs
from game.config import Settings
from game.input.autoplay import AutoplaySource
from game.input.keyboard import KeyboardSource
from game.screens.gameplay import FrameSongClock, GameplayScreen, PlaySetup
from game.services import Services, UserDirs

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def song():
    songs, _ = scan_songs([ROOT / "assets" / "songs"])
    return songs[0]


def _app(gl_window, tmp_path: Path, fps: float) -> tuple[App, ManualClock]:
    manual = ManualClock(fps)
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "c", tmp_path / "d"))
    return App(window=gl_window, clock=manual, services=services, step=manual.step), manual


def test_two_players_side_by_side(ctx, gl_window, tmp_path: Path, song) -> None:
    chart = song.charts[0]
    app, manual = _app(gl_window, tmp_path, 8.0)
    # Player 1 plays perfectly, player 2 does nothing.
    setup = PlaySetup(song=song, charts=[chart, chart], sources=[AutoplaySource(chart.notes, players=(0,))],
                      clock=FrameSongClock(manual), settings=Settings())
    reports: list[dict] = []
    frames: list[np.ndarray] = []

    def grab(app_: App, index: int) -> None:
        if index == 40:
            frames.append(gl_window.read_rgb())

    def finished(player_reports: list[dict]) -> None:
        reports.extend(player_reports)
        app.pop()

    app.frame_hook = grab
    app.push(GameplayScreen(setup, finished))
    app.run()
    app.release()
    total = chart.notes.judged_count()
    assert reports[0]["judgments"]["W1"] == total
    assert reports[1]["judgments"]["Miss"] == total
    # Both tracks are drawn: receptors at a quarter and at three quarters of the width.
    frame = frames[0].astype(int)
    h, w, _ = frame.shape
    band = frame[int(h * 0.12):int(h * 0.2)]
    left = band[:, : w // 2].max(axis=2)
    right = band[:, w // 2:].max(axis=2)
    assert (left > 150).sum() > 20 and (right > 150).sum() > 20


def test_keyboard_events_are_judged_at_their_own_time(ctx, gl_window, tmp_path: Path, song) -> None:
    """A key press read between frames is stamped with the song time it was read at, not a frame time."""
    chart = song.charts[0]
    app, manual = _app(gl_window, tmp_path, 20.0)
    keyboard = KeyboardSource()
    setup = PlaySetup(song=song, charts=[chart], sources=[keyboard], clock=FrameSongClock(manual),
                      settings=Settings(), keyboard=keyboard)
    screen = GameplayScreen(setup)
    app.push(screen)
    keys = (pygame.K_LEFT, pygame.K_DOWN, pygame.K_UP, pygame.K_RIGHT)
    first = float(chart.notes.time[0])
    panel = int(chart.notes.panel[0])
    # Advance to the frame nearest the first note, then press.
    while setup.clock.now() < first - 1e-9:
        screen.update(manual.now())
        manual.step()
    screen.handle(pygame.event.Event(pygame.KEYDOWN, key=keys[panel]))
    screen.handle(pygame.event.Event(pygame.KEYUP, key=keys[panel]))
    screen.update(manual.now())
    judge = screen.session.judges[0]
    assert judge.judgment[0] != 0
    assert abs(judge.offset[0] - (setup.clock.now() - first)) < 1e-9
    app.pop()
    app.release()
