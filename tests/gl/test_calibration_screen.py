"""Sync calibration in the real app loop: taps on the click track propose an offset; Enter accepts it."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pygame
from PIL import Image

from game.app import App
from game.clock import FrameSongClock, ManualClock
from game.config import Settings, load_settings
from game.content.sync_song import CALIBRATION_FILE, CALIBRATION_TRACK
from game.screens.calibration import CalibrationScreen
from game.screens.options import OptionsScreen
from game.screens.stage_choice import StageChoice
from game.services import Services, UserDirs

FPS = 50.0  # 20 ms frames: taps land exactly on frame times


def _run_taps(gl_window, tmp_path: Path, late_ms: list[float], then: int, shot: Path | None = None
              ) -> tuple[App, CalibrationScreen, object]:
    """Tap a panel key ``late_ms[i]`` after beat i (from the 2nd beat), then press key ``then``.

    Returns the app (its run over: the screens left, the options saved), the screen and the last top screen.
    """
    pygame.event.clear()
    manual = ManualClock(FPS)
    services = Services(settings=Settings(audio_offset_ms=5.0), dirs=UserDirs(tmp_path / "c", tmp_path / "d"))
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    beats = CALIBRATION_TRACK.beats()[1:]
    tap_frames = {int(round((b + e / 1000.0) * FPS)): pygame.K_DOWN for b, e in zip(beats, late_ms, strict=False)}
    last = max(tap_frames)
    tap_frames[last + 2] = then
    tops = []

    def hook(app_: App, index: int) -> None:
        tops.append(app_.top)
        if index + 1 in tap_frames:  # read at the start of the next frame, at its song time
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=tap_frames[index + 1], mod=0))
        if shot is not None and index == last + 1:
            Image.fromarray(gl_window.read_rgb()).save(shot)

    app.frame_hook = hook
    options = OptionsScreen(StageChoice())
    app.push(options)
    screen = CalibrationScreen(clock=FrameSongClock(manual))
    app.push(screen)
    app.run(max_frames=last + 4)
    app.release()
    return app, screen, tops[-1]


def test_steady_taps_are_accepted_and_saved(ctx, gl_window, tmp_path: Path) -> None:
    late = [20.0, 40.0] * 9  # 18 taps, mean 30 ms late, spread 10 ms
    app, screen, top = _run_taps(gl_window, tmp_path, late, pygame.K_RETURN, tmp_path / "calibration.png")
    assert screen.proposal.accepted and screen.proposal.used == 18
    assert abs(screen.proposal.change_ms - 30.0) < 1e-6
    assert app.settings.audio_offset_ms == 35.0, "the change adds to the offset in force"
    assert isinstance(top, OptionsScreen), "accepting returns to the options"
    assert app.services.messages == ["audio offset +5.0 ms -> +35.0 ms"]
    path = tmp_path / "c" / "settings.toml"
    assert tomllib.loads(path.read_text()) == {"audio_offset_ms": 35.0}
    assert load_settings(path)[0].audio_offset_ms == 35.0
    image = np.asarray(Image.open(tmp_path / "calibration.png"))
    assert image.shape[:2] == gl_window.size[::-1] and image.std() > 5


def test_uneven_taps_are_not_accepted(ctx, gl_window, tmp_path: Path) -> None:
    late = [-60.0, 60.0, 0.0, 80.0, -80.0, 20.0] * 3
    app, screen, top = _run_taps(gl_window, tmp_path, late, pygame.K_RETURN)
    assert not screen.proposal.accepted and "uneven" in screen.proposal.reason
    assert top is screen, "Enter does nothing without a steady proposal"
    assert app.settings.audio_offset_ms == 5.0 and not (tmp_path / "c" / "settings.toml").exists()


def test_the_calibration_song_is_the_click_track() -> None:
    import soundfile as sf

    audio, rate = sf.read(CALIBRATION_FILE)
    assert abs(len(audio) / rate - CALIBRATION_TRACK.length_s) < 0.01
    envelope = np.abs(audio)
    for beat in CALIBRATION_TRACK.beats()[[0, 1, 30, -1]]:
        i = int(beat * rate)
        window = envelope[i - 2000:i + 2000]
        onset = (i - 2000 + np.argmax(window > 0.1 * window.max())) / rate
        assert abs(onset - beat) < 0.003
        assert envelope[i - 8000:i - 3000].max() < 0.05, "silence between the clicks"
