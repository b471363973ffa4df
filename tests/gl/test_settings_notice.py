"""A settings file kept aside at start-up is said on screen (not only on the console) before anything is saved."""

from __future__ import annotations

import argparse
import tomllib
from pathlib import Path

import numpy as np
import pygame

from game.app import App
from game.clock import ManualClock
from game.commands.play import load_services
from game.screens.options import OptionsScreen
from game.screens.stage_choice import StageChoice
from game.screens.title import TitleScreen
from game.services import UserDirs

BROKEN = b'volume = 0.4\naudio_offset_ms = 25.0\n[bindings.p1]\nleft = "a"\nscroll_speed = = 3\n'


def _first_frame(gl_window, dirs: UserDirs, notes: bool, wall: list[float]) -> tuple[App, np.ndarray]:
    services = load_services(argparse.Namespace(songs_dir=[]), dirs)
    manual = ManualClock(10.0)
    app = App(window=gl_window, clock=manual, services=services, step=manual.step, timer=lambda: wall[0])
    if notes:
        app.show_notes(services.messages)
    app.push(TitleScreen(StageChoice()))
    wall[0] += 10.0  # start-up takes a while: the note's time starts when it is first drawn
    app.run(max_frames=1)
    return app, gl_window.read_rgb()


def test_a_broken_settings_file_is_shown_on_screen_and_kept(ctx, gl_window, tmp_path: Path) -> None:
    dirs = UserDirs(tmp_path / "config", tmp_path / "data")
    dirs.config.mkdir(parents=True)
    dirs.settings_file.write_bytes(BROKEN)
    wall = [100.0]
    app, shown = _first_frame(gl_window, dirs, True, wall)
    kept = sorted(dirs.config.glob("settings.toml.corrupt-*"))
    assert len(kept) == 1 and kept[0].read_bytes() == BROKEN
    assert [text for text, _ in app.notes] == app.services.messages and kept[0].name in app.notes[0][0]
    assert app.notes[0][1] == 110.0, "the message's time starts at the frame that shows it"
    app.release()
    _, plain = _first_frame(gl_window, dirs, False, [100.0])  # the same frame without the notes
    h = shown.shape[0]
    changed = np.abs(shown.astype(int) - plain.astype(int)).max(axis=2) > 30
    assert changed[int(h * 0.8):, : shown.shape[1] // 2].mean() > 0.05, "the notice is drawn at the bottom left"
    assert not changed[: int(h * 0.5)].any(), "nothing else changes"


def test_changing_one_option_after_it_keeps_the_old_file(ctx, gl_window, tmp_path: Path) -> None:
    dirs = UserDirs(tmp_path / "config", tmp_path / "data")
    dirs.config.mkdir(parents=True)
    dirs.settings_file.write_bytes(BROKEN)
    services = load_services(argparse.Namespace(songs_dir=[]), dirs)
    manual = ManualClock(10.0)
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    options = OptionsScreen(StageChoice())
    app.push(options)
    options.index = next(i for i, r in enumerate(options.rows) if getattr(r, "attr", None) == "judge_scale")
    options.handle(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_RIGHT, mod=0))
    app.pop()  # leaving the options saves
    assert tomllib.loads(dirs.settings_file.read_text()) == {"judge_scale": app.settings.judge_scale}
    kept = sorted(dirs.config.glob("settings.toml.corrupt-*"))
    assert len(kept) == 1 and kept[0].read_bytes() == BROKEN
    app.release()
