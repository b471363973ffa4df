"""The options screen in the real app loop: binding keys, conflicts, saving, and settings applied to stages."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pygame
from PIL import Image

from game.app import App
from game.chart.library import scan_songs
from game.clock import FrameSongClock, ManualClock
from game.commands.play import load_services
from game.config import Settings, key_bindings
from game.input.autoplay import AutoplaySource
from game.input.keyboard import KeyboardSource
from game.plays import PlaySetup
from game.screens.gameplay import GameplayScreen
from game.screens.option_rows import BindingRow
from game.screens.options import OptionsScreen
from game.screens.stage_choice import StageChoice
from game.screens.title import TitleScreen
from game.services import Services, UserDirs

ROOT = Path(__file__).resolve().parents[2]


def _app(gl_window, tmp_path: Path, settings: Settings | None = None) -> App:
    manual = ManualClock(10.0)
    services = Services(settings=settings or Settings(), dirs=UserDirs(tmp_path / "config", tmp_path / "data"))
    return App(window=gl_window, clock=manual, services=services, step=manual.step)


def _keys(app: App, keys: list[int], shots: dict[int, np.ndarray] | None = None) -> None:
    """Run the app, one key per frame (each read at the start of the next frame), until the stack empties."""
    pygame.event.clear()
    script = list(keys)

    def hook(app_: App, index: int) -> None:
        if shots is not None:
            shots[index] = app_.window.read_rgb()
        if script:
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=script.pop(0), mod=0))

    app.frame_hook = hook
    app.run(max_frames=len(keys) + 5)
    app.release()


def _row(options: OptionsScreen, player: int, panel: int) -> int:
    return next(i for i, r in enumerate(options.rows) if r == BindingRow(player, panel))


def test_a_key_bound_in_the_options_is_saved_and_used_next_time(ctx, gl_window, tmp_path: Path) -> None:
    app = _app(gl_window, tmp_path)
    app.push(TitleScreen(StageChoice()))
    options = OptionsScreen(StageChoice())
    downs = [pygame.K_DOWN] * _row(options, 0, 0)
    # O opens the options from the title; down to "P1 Left", Enter, press A; Esc saves, Esc quits the title.
    _keys(app, [pygame.K_o, *downs, pygame.K_RETURN, pygame.K_a, pygame.K_ESCAPE, pygame.K_ESCAPE])
    assert app.log == ["TitleScreen", "OptionsScreen"]
    path = tmp_path / "config" / "settings.toml"
    assert tomllib.loads(path.read_text()) == {"bindings": {"p1": {"left": "a"}}}, "only the difference"
    services = load_services(type("Args", (), {"songs_dir": []})(), UserDirs(tmp_path / "config", tmp_path / "x"))
    assert not services.messages
    source = KeyboardSource(key_bindings(services.settings))
    source.feed(pygame.K_a, True, 1.25)
    source.feed(pygame.K_LEFT, True, 1.5)
    assert [(e.player, e.panel, e.t) for e in source.poll(2.0)] == [(0, 0, 1.25)]


def test_a_taken_key_is_swapped_and_said(ctx, gl_window, tmp_path: Path) -> None:
    app = _app(gl_window, tmp_path)
    options = OptionsScreen(StageChoice())
    app.push(options)
    row = _row(options, 0, 0)
    shots: dict[int, np.ndarray] = {}
    # Bind P1 Left to keypad 2 (P2 Down's key); then Enter and Escape: the binding is cancelled.
    keys = [pygame.K_DOWN] * row + [pygame.K_RETURN, pygame.K_KP2, pygame.K_RETURN, pygame.K_ESCAPE]
    pygame.event.clear()
    script = list(keys)
    messages: list[str] = []

    def hook(app_: App, index: int) -> None:
        shots[index] = app_.window.read_rgb()
        messages.append(options.message)
        if script:
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=script.pop(0), mod=0))

    app.frame_hook = hook
    app.run(max_frames=len(keys) + 1)
    bound = row + 2  # the frame drawn after the key press
    assert messages[bound] == "P1 Left = kp2; P2 Down took its old key (left)"
    assert messages[bound + 2] == "binding cancelled"
    Image.fromarray(shots[bound]).save(tmp_path / "options.png")
    settings = app.settings
    assert settings.bindings == {"p1": {"left": "kp2"}, "p2": {"down": "left"}}
    assert BindingRow(1, 1).value(settings) == "left" and BindingRow(0, 0).value(settings) == "kp2"
    assert not np.array_equal(shots[bound][-40:], shots[row][-40:]), "the message is on screen"
    saved = tomllib.loads((tmp_path / "config" / "settings.toml").read_text())
    assert saved == {"bindings": {"p1": {"left": "kp2"}, "p2": {"down": "left"}}}
    app.release()


def test_left_and_right_change_values_and_apply_at_once(ctx, gl_window, tmp_path: Path) -> None:
    stages = StageChoice()
    app = _app(gl_window, tmp_path)
    app.push(OptionsScreen(stages))
    names = [r.label for r in app.top.rows]
    keys = [pygame.K_RIGHT] * 3  # audio offset +3 ms (the first row)
    row = names.index("Audio offset")
    for name in ("Default stage", "Shadow quality", "Outlines"):  # each one step to the right
        keys += [pygame.K_DOWN] * (names.index(name) - row) + [pygame.K_RIGHT]
        row = names.index(name)
    _keys(app, [*keys, pygame.K_ESCAPE])
    settings = app.settings
    assert settings.audio_offset_ms == 3.0 and settings.shadow_quality == "low" and settings.outlines is False
    assert settings.default_stage == stages.cycle("simple", 1) == stages.default, "the new default is in use"
    saved = tomllib.loads((tmp_path / "config" / "settings.toml").read_text())
    assert saved == {"audio_offset_ms": 3.0, "default_stage": stages.default, "shadow_quality": "low",
                     "outlines": False}


def test_graphics_settings_reach_the_stage(ctx, gl_window, tmp_path: Path) -> None:
    song = scan_songs([ROOT / "assets" / "songs"])[0][0]
    chart = song.charts[0]
    settings = Settings(shadow_quality="low", outlines=False)
    for stage, check in (("stonehenge", lambda e: (e.settings.map_size, e.settings.filter) == (512, "bilinear")),
                         ("showcase", lambda e: e.settings.outline_width_px == 0.0)):
        app = _app(gl_window, tmp_path, settings)
        setup = PlaySetup(song=song, charts=[chart], sources=[AutoplaySource(chart.notes)],
                          clock=FrameSongClock(app.clock), settings=settings, stage=stage, dancer=False)
        screen = GameplayScreen(setup)
        app.push(screen)
        assert screen.stage is not None and check(screen.stage.effect), stage
        app.pop()
        app.release()


def test_song_select_opens_the_options_and_has_no_replay_before_a_score(ctx, gl_window, tmp_path: Path) -> None:
    from game.screens.song_select import SongSelectScreen

    app = _app(gl_window, tmp_path)
    app.services.songs = scan_songs([ROOT / "assets" / "songs"])[0][:1]
    select = SongSelectScreen(StageChoice(off=True))
    app.push(select)
    select.handle(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_r, mod=pygame.KMOD_CTRL))
    assert app.top is select and len(app.services.messages) == 1 and "no scores yet" in app.services.messages[0]
    select.handle(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_o, mod=pygame.KMOD_CTRL))
    assert isinstance(app.top, OptionsScreen) and app.top.stages is select.stages
    app.pop()
    app.pop()
    app.release()
    assert not (tmp_path / "config" / "settings.toml").exists(), "nothing changed: nothing written"


def test_settings_that_cannot_be_saved_are_one_message_and_stay_in_use(ctx, gl_window, tmp_path: Path) -> None:
    (tmp_path / "config").write_text("a file where the config folder should be")
    app = _app(gl_window, tmp_path)
    app.push(OptionsScreen(StageChoice()))
    _keys(app, [pygame.K_RIGHT, pygame.K_ESCAPE])
    assert app.settings.audio_offset_ms == 1.0
    assert len(app.services.messages) == 1 and "cannot save the settings" in app.services.messages[0]
    assert "settings.toml" in app.services.messages[0]
