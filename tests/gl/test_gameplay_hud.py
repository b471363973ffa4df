"""What the player sees in play (issue 18): hold to quit and to give up, the song block's BPM as it changes,
the full-combo moment, the score beside (never under) the lanes, the life graph, two players on their own
charts, and an idle failed player kept out of the score table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygame
import pytest

from game.app import App
from game.chart.library import scan_songs
from game.clock import FrameSongClock, ManualClock
from game.config import Settings
from game.input.autoplay import AutoplaySource
from game.paths import BUNDLED_SONGS
from game.play import PlaySession
from game.play.presets import judge_preset
from game.plays import build_play, keep_scores
from game.render.batch2d import Batch2D
from game.render.text import TextRenderer
from game.screens.base import Frame
from game.screens.gameplay import GIVE_UP_HOLD_S, QUIT_HOLD_S, GameplayScreen
from game.screens.song_hud import SongHud, full_combo
from game.screens.track_view import TrackLayout, score_place
from game.services import Services, UserDirs


@pytest.fixture(scope="module")
def songs():
    found, _ = scan_songs([BUNDLED_SONGS])
    return {s.title: s for s in found}


def _app(gl_window, tmp_path: Path, fps: float = 30.0) -> tuple[App, ManualClock]:
    manual = ManualClock(fps)
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "c", tmp_path / "d"))
    return App(window=gl_window, clock=manual, services=services, step=manual.step), manual


def _run_with_keys(app: App, screen: GameplayScreen, script: dict[int, tuple[int, int]], frames: int) -> None:
    def hook(app_: App, index: int) -> None:
        if index in script:
            kind, key = script[index]
            pygame.event.post(pygame.event.Event(kind, key=key, mod=0, unicode="", scancode=0))

    app.frame_hook = hook
    app.push(screen)
    app.run(max_frames=frames)


def test_a_tap_of_escape_does_not_leave_holding_it_does(ctx, gl_window, tmp_path, songs) -> None:
    song = songs["Neon Arcade"]
    app, manual = _app(gl_window, tmp_path)
    setup = build_play(song, song.charts[0], Settings(), FrameSongClock(manual), [])
    screen = GameplayScreen(setup)
    hold_frames = int(QUIT_HOLD_S * 30) + 2
    _run_with_keys(app, screen, {3: (pygame.KEYDOWN, pygame.K_ESCAPE), 4: (pygame.KEYUP, pygame.K_ESCAPE),
                                 10: (pygame.KEYDOWN, pygame.K_ESCAPE)}, 10 + hold_frames + 5)
    assert screen.done and not app.stack
    assert app.frames >= 10 + QUIT_HOLD_S * 30  # not at the tap: after the hold
    app.release()


def test_holding_enter_gives_the_song_up_to_failed_results(ctx, gl_window, tmp_path, songs) -> None:
    song = songs["Neon Arcade"]
    app, manual = _app(gl_window, tmp_path)
    reports: list[dict] = []
    setup = build_play(song, song.charts[0], Settings(), FrameSongClock(manual), [AutoplaySource(song.charts[0].notes)])
    screen = GameplayScreen(setup, reports.extend)
    _run_with_keys(app, screen, {60: (pygame.KEYDOWN, pygame.K_RETURN)}, 60 + int(GIVE_UP_HOLD_S * 30) + 5)
    assert reports and reports[0]["failed"] and screen.t < setup.charts[0].notes.time[-1]
    assert reports[0]["life_graph"] and all(0.0 <= life <= 1.0 for _, life in reports[0]["life_graph"])
    app.release()


def test_the_bpm_shown_follows_the_song_and_flashes_when_it_changes(ctx, gl_window, songs) -> None:
    song = songs["Gear Shift"]  # 120 -> 160
    chart = song.charts[-1]
    hud = SongHud(song, [chart])
    session = PlaySession.for_preset([chart.notes], judge_preset("stepmania"))
    batch = Batch2D(ctx)
    frame = Frame(ctx=ctx, batch=batch, text=TextRenderer(ctx, batch=batch), width=640, height=360)
    change = next(float(chart.timing.seconds_at(beat)) for beat, bpm in chart.timing.bpms if bpm == 160.0)
    shown = {}
    for t in np.linspace(0.0, float(chart.notes.time[-1]), 400):
        hud.draw(frame, session.snapshot(float(t)), float(t), 0.5, [TrackLayout(frame, 0, 1)])
        shown[float(t)] = hud._bpm_shown
    assert all(v == "120" for t, v in shown.items() if t < change - 0.01)
    assert all(v == "160" for t, v in shown.items() if t > change + 0.01)
    assert abs(hud._bpm_changed - change) < 0.5  # the change flashes from when it came
    frame.text.release()
    batch.release()


def test_a_full_combo_is_named_by_its_worst_judgment(songs) -> None:
    chart = songs["Neon Arcade"].charts[0]
    session = PlaySession.for_preset([chart.notes], judge_preset("stepmania"))
    from game.input.events import PanelEvent

    events = []
    for t, panel, end in zip(chart.notes.time, chart.notes.panel, chart.notes.end_time, strict=True):
        events += [PanelEvent(0, int(panel), True, float(t) + 0.03),  # every hit a Perfect (30 ms)
                   PanelEvent(0, int(panel), False, max(float(end), float(t)) + 0.06)]
    assert full_combo(session.snapshot(0.0).players[0]) is None  # nothing judged yet
    session.feed(sorted(events, key=lambda e: e.t))
    session.advance(float(chart.notes.end_time.max()) + 2)
    level = full_combo(session.snapshot(float(chart.notes.end_time.max()) + 2).players[0])
    assert level is not None and level.name == "W2"


@pytest.mark.parametrize("size", [(800, 600), (1280, 720), (1920, 1080)])
@pytest.mark.parametrize("players", [1, 2])
def test_the_score_is_beside_the_lanes_never_over_them(size, players) -> None:
    frame = Frame(ctx=None, batch=None, text=None, width=size[0], height=size[1])
    lanes = [TrackLayout(frame, p, players) for p in range(players)]
    for p, lay in enumerate(lanes):
        x, anchor, room = score_place(lay, p, players, size[0])
        span = (x - room, x) if anchor == "topright" else (x, x + room)
        assert room > size[1] * 0.1  # room for "100.00%"
        for other in lanes:
            assert span[1] <= other.left or span[0] >= other.left + other.width or \
                (anchor == "topleft" and x >= other.left + other.width) or (anchor == "topright" and x <= other.left)


def test_two_players_on_their_own_charts_score_in_their_own_tables(ctx, gl_window, tmp_path, songs) -> None:
    song = songs["Night Circuit"]
    easy, hard = song.charts[1], song.charts[3]
    app, manual = _app(gl_window, tmp_path, 8.0)
    setup = build_play(song, easy, Settings(), FrameSongClock(manual),
                       [AutoplaySource(easy.notes, players=(0,))], charts=[easy, hard])
    reports: list[dict] = []
    app.push(GameplayScreen(setup, reports.extend))
    while not reports:
        app.top.update(0.0)
        manual.step()
    assert [len(c.notes) for c in setup.charts] == [len(easy.notes), len(hard.notes)]
    ranks = keep_scores(app, song, [easy, hard], reports, setup.events)
    assert ranks == [1, None]  # player 2 never stepped and failed: not a score
    assert len(app.scores.top(song, easy)) == 1 and app.scores.top(song, hard) == []
    app.pop()
    app.release()
