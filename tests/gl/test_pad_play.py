"""Pads in the real app loop: plugged in mid-song, pressed, pulled out (no crash, named on screen); the pad
binding screen learning a pad from scripted events; menus driven from the pad; and a live play at 10 fps
whose presses, stamped as they reach the game, judge as the same presses replayed at 240 fps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygame
import pytest

from game.app import App
from game.bench.input_stamps import VirtualPad, live_run, replay_judgments
from game.chart.library import scan_songs
from game.clock import FrameSongClock, ManualClock
from game.config import Settings, key_bindings
from game.input.keyboard import KeyboardSource
from game.input.pads import PadRegistry
from game.paths import BUNDLED_SONGS
from game.plays import build_play
from game.screens.gameplay import GameplayScreen
from game.screens.pad_binding import PadBindingScreen
from game.services import Services, UserDirs


@pytest.fixture(scope="module")
def song():
    songs, _ = scan_songs([BUNDLED_SONGS])
    return next(s for s in songs if s.title == "Neon Arcade")


def services_with_pads(tmp_path: Path, settings: Settings) -> Services:
    names = {0: (31, "USB Dance Mat"), 1: (32, "Second Mat")}
    pads = PadRegistry(open_pad=lambda i: (VirtualPad(*names[i]), {}))
    return Services(settings=settings, dirs=UserDirs(tmp_path / "c", tmp_path / "d"), pads=pads)


def post(kind: int, **attrs: object) -> None:
    pygame.event.post(pygame.event.Event(kind, **attrs))


def test_a_pad_plugged_in_mid_song_plays_and_pulling_it_out_lets_go(ctx, gl_window, tmp_path, song) -> None:
    chart = song.charts[0]
    settings = Settings(bindings={"p1": {name: [key, f"joy0:button{i}"] for i, (name, key) in
                                         enumerate((("left", "left"), ("down", "down"), ("up", "up"),
                                                    ("right", "right")))}})
    services = services_with_pads(tmp_path, settings)
    manual = ManualClock(30.0)
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    keyboard = KeyboardSource(key_bindings(settings))
    setup = build_play(song, chart, settings, FrameSongClock(manual), [keyboard], keyboard=keyboard)
    screen = GameplayScreen(setup)
    first = float(chart.notes.time[0])
    note_panel = int(chart.notes.panel[0])
    script = {}

    def hook(app_: App, index: int) -> None:
        t = screen.t
        if "added" not in script and t > first - 1.0:
            script["added"] = index
            post(pygame.JOYDEVICEADDED, device_index=0)
        elif "pressed" not in script and t >= first - 0.01:
            script["pressed"] = index
            post(pygame.JOYBUTTONDOWN, instance_id=31, joy=0, button=note_panel)
        elif "pressed" in script and "removed" not in script and index >= script["pressed"] + 3:
            script["removed"] = index  # pulled out with the button held
            post(pygame.JOYDEVICEREMOVED, instance_id=31)
        elif "removed" in script and index >= script["removed"] + 3:
            app_.quit()

    app.frame_hook = hook
    app.push(screen)
    app.run(max_frames=600)
    notes = [n for n, _ in app.notes]
    assert "pad 'USB Dance Mat' (joy0) connected: bind it in Options: Bind pad" in notes
    assert "pad 'USB Dance Mat' (joy0) disconnected" in notes
    presses = [e for e in setup.events if e.panel == note_panel]
    assert [e.pressed for e in presses] == [True, False]  # pressed on the pad, let go when it went
    assert abs(presses[0].t - first) <= 1 / 30.0 + 1e-9
    assert screen.play.snapshot.players[0].judgment[0] != 0  # the first note was judged from the pad
    app.release()


def test_the_binding_screen_learns_a_pad_in_four_presses(ctx, gl_window, tmp_path) -> None:
    services = services_with_pads(tmp_path, Settings())
    manual = ManualClock(30.0)
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    screen = PadBindingScreen(0)
    script = [(pygame.JOYDEVICEADDED, {"device_index": 0})]
    for button in (4, 4, 5, 6, 7):  # the second 4 is refused: already Left
        script += [(pygame.JOYBUTTONDOWN, {"instance_id": 31, "button": button}),
                   (pygame.JOYBUTTONUP, {"instance_id": 31, "button": button})]
    script += [(pygame.KEYDOWN, {"key": pygame.K_RETURN, "mod": 0})]  # start and back skipped
    seen: list[str] = []

    def hook(app_: App, index: int) -> None:
        if index < len(script):
            kind, attrs = script[index]
            post(kind, **attrs)
        seen.append(screen.message)

    app.frame_hook = hook
    app.push(screen)
    app.run(max_frames=len(script) + 5)
    assert "joy0:button4 is already left: press another" in seen
    assert screen.saved and not app.stack
    table = key_bindings(services.settings)
    assert [table.lookup(f"joy0:button{b}") for b in (4, 5, 6, 7)] == [(0, 0), (0, 1), (0, 2), (0, 3)]
    assert table.lookup(pygame.K_LEFT) == (0, 0)  # the keys stay
    app.release()


def test_menus_follow_the_pad(ctx, gl_window, tmp_path) -> None:
    settings = Settings(bindings={"p1": {"down": ["down", "joy0:button1"], "back": "joy0:button8"}})
    services = services_with_pads(tmp_path, settings)
    manual = ManualClock(30.0)
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    got: list[int] = []

    class Menu:
        def on_enter(self, app_): ...
        def on_exit(self): ...
        def update(self, now): ...
        def draw(self, frame): ...

        def handle(self, event):
            if event.type == pygame.KEYDOWN:
                got.append(event.key)

    script = [(pygame.JOYDEVICEADDED, {"device_index": 0}),
              (pygame.JOYBUTTONDOWN, {"instance_id": 31, "button": 1}),
              (pygame.JOYBUTTONUP, {"instance_id": 31, "button": 1}),
              (pygame.JOYBUTTONDOWN, {"instance_id": 31, "button": 8})]
    app.frame_hook = lambda a, i: post(script[i][0], **script[i][1]) if i < len(script) else None
    app.push(Menu())
    app.run(max_frames=8)
    assert got == [pygame.K_DOWN, pygame.K_ESCAPE]
    app.release()


def test_a_live_play_at_10_fps_judges_as_its_presses_replayed_at_240(ctx, gl_window, song) -> None:
    chart = next(c for c in song.charts if c.difficulty == "Hard")
    run = live_run(gl_window, song, chart, "keyboard", 10.0, 6.0)
    assert run["presses"] >= 10 and abs(run["achieved_fps"] - 10.0) < 2.0
    # Stamps follow the presses, not the frames: at 10 fps a frame-time stamp would be up to 100 ms late.
    assert run["p99_ms"] < 20.0, run
    replayed, report = replay_judgments(song, chart, run["_true"], run["_start_s"], run["_end_s"])
    settled = chart.notes.time < run["_end_s"] - 0.6
    assert np.array_equal(replayed[settled], run["_judgments"][settled])
    assert (run["_judgments"][settled] != 0).sum() >= 10
