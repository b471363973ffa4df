"""F12 saves the frame as a PNG in the data folder on any screen; F3 toggles the frame-time overlay."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygame
from PIL import Image

from game.app import App
from game.chart.library import scan_songs
from game.clock import FrameSongClock, ManualClock
from game.config import Settings
from game.input.autoplay import AutoplaySource
from game.plays import PlaySetup
from game.screens.gameplay import GameplayScreen
from game.screens.stage_choice import StageChoice
from game.screens.title import TitleScreen
from game.services import Services, UserDirs

ROOT = Path(__file__).resolve().parents[2]


def _app(gl_window, data: Path, wall: list[float]) -> tuple[App, ManualClock]:
    manual = ManualClock(10.0)
    services = Services(settings=Settings(), dirs=UserDirs(data.parent / "config", data))
    app = App(window=gl_window, clock=manual, services=services, step=manual.step, timer=lambda: wall[0])
    return app, manual


def _press_at(app: App, frames: dict[int, int], grabbed: dict[int, np.ndarray], gl_window) -> None:
    """Post key ``frames[i]`` after frame i is drawn (read at the start of frame i + 1); keep every frame."""

    def hook(app_: App, index: int) -> None:
        grabbed[index] = gl_window.read_rgb()
        if index in frames:
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=frames[index], mod=0))

    app.frame_hook = hook


def test_f12_writes_the_frame_as_a_png(ctx, gl_window, tmp_path: Path) -> None:
    pygame.event.clear()
    app, _ = _app(gl_window, tmp_path / "data", [0.0])
    grabbed: dict[int, np.ndarray] = {}
    _press_at(app, {2: pygame.K_F12}, grabbed, gl_window)
    app.push(TitleScreen(StageChoice()))
    app.run(max_frames=5)
    app.release()
    shots = list((tmp_path / "data" / "screenshots").glob("*.png"))
    assert shots == app.screenshots and len(shots) == 1
    png = np.asarray(Image.open(shots[0]).convert("RGB"))
    assert png.shape == (*gl_window.size[::-1], 3)
    assert np.array_equal(png, grabbed[3]), "the PNG is the frame F12 was pressed on"
    assert not np.array_equal(png, grabbed[4]), "the next frames show where it was saved"
    assert app.services.messages == [f"screenshot saved: {shots[0]}"]
    assert not list((tmp_path / "data" / "screenshots").glob(".*tmp")), "no temporary file is left"


def test_f12_with_an_unwritable_data_folder_is_one_message(ctx, gl_window, tmp_path: Path) -> None:
    pygame.event.clear()
    blocked = tmp_path / "data"
    blocked.write_text("a file where the folder should be")
    app, _ = _app(gl_window, blocked, [0.0])
    _press_at(app, {0: pygame.K_F12}, {}, gl_window)
    app.push(TitleScreen(StageChoice()))
    app.run(max_frames=3)
    app.release()
    assert not app.screenshots and len(app.services.messages) == 1
    assert "cannot save the screenshot" in app.services.messages[0] and str(blocked) in app.services.messages[0]


def test_f3_toggles_the_frame_time_overlay(ctx, gl_window, tmp_path: Path) -> None:
    pygame.event.clear()
    wall = [0.0]
    app, manual = _app(gl_window, tmp_path / "data", wall)
    grabbed: dict[int, np.ndarray] = {}
    _press_at(app, {1: pygame.K_F3, 4: pygame.K_F3}, grabbed, gl_window)
    app.step = lambda: (manual.step(), wall.__setitem__(0, wall[0] + 0.02))  # 50 fps of wall time
    app.push(TitleScreen(StageChoice()))
    app.run(max_frames=7)
    app.release()
    corner = (slice(0, 14), slice(0, 120))
    assert np.array_equal(grabbed[0][corner], grabbed[1][corner])
    assert not np.array_equal(grabbed[2][corner], grabbed[1][corner]), "the overlay is drawn from F3 on"
    assert np.array_equal(grabbed[6][corner], grabbed[0][corner]), "F3 again hides it"
    assert "50.0 fps" in app.stats.text and "20.0 ms/frame" in app.stats.text


def test_overlay_names_the_stage_passes(ctx, gl_window, tmp_path: Path) -> None:
    pygame.event.clear()
    song = scan_songs([ROOT / "assets" / "songs"])[0][0]
    chart = song.charts[0]
    app, manual = _app(gl_window, tmp_path / "data", [0.0])
    app.overlay = True
    setup = PlaySetup(song=song, charts=[chart], sources=[AutoplaySource(chart.notes)],
                      clock=FrameSongClock(manual), settings=Settings(), stage="simple", dancer=False)
    app.push(GameplayScreen(setup))
    app.run(max_frames=2)
    app.release()
    assert "passes: sky, lit" in app.stats.text
