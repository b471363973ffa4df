"""The gameplay screen in the real app loop: two players, keyboard events at their own times, drawing."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pygame
import pytest

from game.app import App
from game.audio.music import MusicPlayer
from game.chart.library import scan_songs
from game.clock import FrameSongClock, ManualClock
from game.config import Settings
from game.input.autoplay import AutoplaySource
from game.input.events import PanelEvent
from game.input.keyboard import KeyboardSource
from game.input.replay import ReplaySource, load_replay
from game.plays import PlaySetup
from game.render.stage_renderer import StageRenderer
from game.scores import ScoreBook
from game.screens import ui
from game.screens.gameplay import GameplayScreen
from game.screens.results import ResultsScreen
from game.screens.song_select import SongSelectScreen
from game.screens.stage_choice import StageChoice
from game.screens.track_view import LANE_BACKDROP, TrackLayout
from game.services import Services, UserDirs
from game.stages import BUNDLED_STAGES, find_stage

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


def _play_frames(app: App, screen: GameplayScreen, gl_window, count: int) -> tuple[np.ndarray, float]:
    """Run ``count`` frames of ``screen``; the last frame's pixels and the song time it showed."""
    shown: list[tuple[np.ndarray, float]] = []

    def grab(app_: App, index: int) -> None:
        shown[:] = [(gl_window.read_rgb(), screen.t)]

    app.frame_hook = grab
    app.push(screen)
    app.run(max_frames=count)
    app.release()
    return shown[0]


def test_stage_is_drawn_first_behind_the_track(ctx, gl_window, tmp_path: Path, song) -> None:
    """Beside the track the frame is the stage alone; inside the lane it is the stage darkened by the backdrop.
    (No dancer: the stage frames it right of the lane, where this compares the stage alone.)"""
    chart = song.charts[0]
    app, manual = _app(gl_window, tmp_path, 4.0)
    setup = PlaySetup(song=song, charts=[chart], sources=[AutoplaySource(chart.notes)],
                      clock=FrameSongClock(manual), settings=Settings(), stage="simple", dancer=False)
    screen = GameplayScreen(setup)
    frame, t = _play_frames(app, screen, gl_window, 12)
    assert screen.stage is None, "the stage is released when the screen exits"
    assert screen.stage_info == {"name": "simple", "effect": "phong", "passes": ["sky", "lit"]}
    assert not app.services.messages
    alone_renderer = StageRenderer(ctx, find_stage("simple"))
    ctx.screen.use()
    alone_renderer.render(t, gl_window.size)
    alone = ctx.screen.read_rgb().astype(int)
    alone_renderer.release()
    frame = frame.astype(int)
    h, w, _ = frame.shape
    layout = TrackLayout(app.frame, 0, 1)
    beside = slice(int(layout.left + layout.width + 20), w)
    # Not compared: the score and the song's block (title, BPM, progress) above 0.16 h, Ready/Go at mid-height.
    rows = np.r_[int(h * 0.16):int(h * 0.34), int(h * 0.52):h]
    diff = np.abs(frame[rows][:, beside] - alone[rows][:, beside]).max(axis=2)
    assert (diff <= 2).mean() > 0.99
    lane = slice(int(layout.left) + 2, int(layout.left + layout.width) - 2)
    darkened = alone[int(h * 0.3):, lane] * (1.0 - LANE_BACKDROP[3])
    close = np.abs(frame[int(h * 0.3):, lane] - darkened).max(axis=2) <= 3
    assert close.mean() > 0.6, "most of the lane shows the stage through the backdrop"
    assert alone[int(h * 0.3):, lane].max(axis=2).mean() > 40, "the stage is not black behind the lane"


def test_unknown_stage_plays_on_the_plain_background(ctx, gl_window, tmp_path: Path, song) -> None:
    chart = song.charts[0]
    app, manual = _app(gl_window, tmp_path, 4.0)
    setup = PlaySetup(song=song, charts=[chart], sources=[AutoplaySource(chart.notes)],
                      clock=FrameSongClock(manual), settings=Settings(), stage="no_such_stage")
    screen = GameplayScreen(setup)
    frame, _ = _play_frames(app, screen, gl_window, 3)
    assert screen.stage_info is None
    assert len(app.services.messages) == 1
    message = app.services.messages[0]
    assert "no_such_stage" in message and "plain background" in message and "\n" not in message
    corner = frame[-6:-2, -10:].reshape(-1, 3)  # below the messages (drawn above the help line)
    assert (np.abs(corner - np.array(ui.BACKGROUND[:3]) * 255) <= 1).all()


def test_song_select_cycles_the_stage_it_plays(ctx, gl_window, tmp_path: Path, song) -> None:
    """Tab (Shift+Tab back) picks the highlighted song's stage; Enter plays the song on it, and saves a replay."""
    song = dataclasses.replace(song, stage="simple")  # a song asking for the one stage of this stage folder
    assets = tmp_path / "assets"
    (assets / "models").mkdir(parents=True)
    (assets / "stages").mkdir()
    shutil.copy(BUNDLED_STAGES.parent / "models" / "simple_floor.glb", assets / "models")
    text = (BUNDLED_STAGES / "simple.toml").read_text()
    (assets / "stages" / "simple.toml").write_text(text)
    (assets / "stages" / "twin.toml").write_text(text.replace('name = "simple"', 'name = "twin"'))
    app, _ = _app(gl_window, tmp_path, 4.0)
    app.services.songs = [song]
    app.services.music = MusicPlayer(None, 44100, 1024)
    choice = StageChoice(dirs=[assets / "stages"], default="simple")
    select = SongSelectScreen(choice)
    app.push(select)
    assert song.stage == "simple" and select.stage_for(song) == "simple"

    def press(key: int, mod: int = 0) -> None:
        select.handle(pygame.event.Event(pygame.KEYDOWN, key=key, mod=mod))

    press(pygame.K_TAB)
    assert select.stage_for(song) == "twin"
    press(pygame.K_TAB, pygame.KMOD_LSHIFT)
    press(pygame.K_TAB, pygame.KMOD_LSHIFT)
    assert select.stage_for(song) == "twin"
    press(pygame.K_RETURN)
    play = app.top
    assert isinstance(play, GameplayScreen) and play.setup.stage == "twin"
    play.update(0.0)
    play.draw(app.frame)
    assert play.stage_info == {"name": "twin", "effect": "phong", "passes": ["sky", "lit"]}
    play.handle(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_LEFT))
    play.update(0.0)
    play.finish()  # the song's end: the replay is saved, the results replace the play
    assert isinstance(app.top, ResultsScreen) and play.stage is None
    replays = list((tmp_path / "d" / "replays").glob("*.jsonl"))
    assert len(replays) == 1
    replay = load_replay(replays[0])
    assert (replay.header.song, replay.header.difficulty) == (song.name, song.charts[0].difficulty)
    assert [(e.panel, e.pressed) for e in replay.events] == [(0, True)]
    assert app.top.ranks == [1], "the first play of a chart tops its table"
    assert ScoreBook.load(app.services.dirs).top(song, song.charts[0])[0].replay == replays[0].name
    app.run(max_frames=1)
    app.release()


def test_results_show_and_keep_the_score(ctx, gl_window, tmp_path: Path, song) -> None:
    """A play that ends goes into the chart's table; results show it highlighted; R watches its replay."""
    chart = song.charts[0]
    app, manual = _app(gl_window, tmp_path, 2.0)
    app.services.songs = [song]
    app.services.music = MusicPlayer(None, 44100, 1024)
    select = SongSelectScreen(StageChoice(off=True))
    app.push(select)
    first = PanelEvent(0, int(chart.notes.panel[0]), True, float(chart.notes.time[0]))
    for _ in range(2):  # a perfect play, then one with a single step (failed, but danced: it is a score)
        select.handle(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_RETURN, mod=0))
        play = app.top
        perfect = not list((tmp_path / "d" / "replays").glob("*.jsonl"))
        play.setup.sources = [AutoplaySource(chart.notes)] if perfect else [ReplaySource([first])]
        play.setup.clock = FrameSongClock(manual)  # exact song time instead of the (silent) audio clock
        play.setup.clock.start(play.start_s)
        while app.top is play:
            play.update(0.0)
            manual.step()
        results = app.top
        assert isinstance(results, ResultsScreen)
        if perfect:
            results.handle(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_RETURN, mod=0))
    assert results.ranks == [2] and results.table[0].percent == 100.0 and results.table[1].percent < 100.0
    book = ScoreBook.load(app.services.dirs)
    kept = book.top(song, chart)
    assert [(e.grade, e.judgments["W1"]) for e in kept] == [("AAAA", chart.notes.judged_count()), ("F", 1)]
    assert [len(load_replay(book.replay_path(e)).events) for e in kept][1] == 1
    results.ranks = [1]
    results.handle(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_r, mod=0))  # watch the best play
    watch = app.top
    assert isinstance(watch, GameplayScreen) and watch.setup.recorder is None
    watch.setup.clock = FrameSongClock(manual)
    watch.setup.clock.start(watch.start_s)
    while app.top is watch:
        watch.update(0.0)
        manual.step()
    assert app.top is results, "the replay ends back on the results"
    assert watch.session.report(0)["judgments"]["W1"] == chart.notes.judged_count()
    results.ranks = [2]  # the play just made
    shown: list[np.ndarray] = []
    app.frame_hook = lambda app_, index: shown.append(gl_window.read_rgb())
    app.run(max_frames=app.frames + 1)
    app.release()
    rows = _highlighted_rows(shown[0])
    h = shown[0].shape[0]
    assert len(rows) == 1 and abs(rows[0] - h * 0.3) < h * 0.02, "the table's second row is highlighted"


def _highlighted_rows(frame: np.ndarray) -> list[int]:
    """Top rows of the highlight bands of the score table, seen in a pixel column right of its text."""
    a = ui.HIGHLIGHT[3]
    color = (np.array(ui.HIGHLIGHT[:3]) * a + np.array(ui.BACKGROUND[:3]) * (1 - a)) * 255
    column = frame[:, int(frame.shape[1] * (0.6 + 0.37 * 1.01))].astype(int)
    lit = np.abs(column - color).max(axis=1) <= 3
    return [y for y in range(1, len(lit)) if lit[y] and not lit[y - 1]]


def test_stage_failing_mid_song_falls_back_to_the_plain_background(ctx, gl_window, tmp_path: Path, song) -> None:
    chart = song.charts[0]
    app, manual = _app(gl_window, tmp_path, 4.0)
    setup = PlaySetup(song=song, charts=[chart], sources=[AutoplaySource(chart.notes)],
                      clock=FrameSongClock(manual), settings=Settings(), stage="simple")
    screen = GameplayScreen(setup)
    def stage_objects() -> int:  # live GL objects other than the 2D batch's and the text cache's
        return sum(1 for obj in ctx.live_objects() if not obj.label.startswith(("text:", "batch2d")))

    app.push(screen)
    assert screen.stage is not None and stage_objects() > 0

    def broken(t: float, size: tuple[int, int], extra: object = (), players: int = 1) -> list[str]:
        raise RuntimeError("GL_OUT_OF_MEMORY\nmore detail")

    screen.stage.render = broken
    screen.update(manual.now())
    screen.draw(app.frame)
    assert screen.stage is None and screen.stage_info is None
    assert stage_objects() == 0, "the broken stage's GL objects are released at once"
    assert len(app.services.messages) == 1
    message = app.services.messages[0]
    assert "simple.toml" in message and "GL_OUT_OF_MEMORY" in message and "\n" not in message
    corner = gl_window.read_rgb()[-40:-30, -10:].reshape(-1, 3)  # above the message along the bottom
    assert (np.abs(corner - np.array(ui.BACKGROUND[:3]) * 255) <= 1).all()
    app.pop()
    app.release()


def test_dancer_on_the_stage_and_a_too_slow_stage_falls_back_to_simple(ctx, gl_window, tmp_path: Path,
                                                                       song) -> None:
    """Live play measures its frame rate: a stage slower than 20 fps gives way to the simple one, once."""
    chart = song.charts[0]
    app, manual = _app(gl_window, tmp_path, 30.0)
    wall = iter(np.arange(0.0, 100.0, 0.1))  # every frame takes 100 ms: 10 fps
    setup = PlaySetup(song=song, charts=[chart], sources=[AutoplaySource(chart.notes)],
                      clock=FrameSongClock(manual), settings=Settings(), stage="showcase",
                      frame_timer=lambda: float(next(wall)))
    screen = GameplayScreen(setup)
    app.push(screen)
    assert screen.dancer is not None, "the dancer stands on the stage"
    for _ in range(40):
        screen.update(manual.now())
        screen.draw(app.frame)
        manual.step()
    assert screen.stage.descriptor.name == "simple" and screen.dancer is not None
    assert len(app.services.messages) == 1 and "'showcase'" in app.services.messages[0]
    app.pop()
    assert screen.stage is None and screen.dancer is None
    app.release()


def test_two_players_each_keep_their_own_score_and_replay(ctx, gl_window, tmp_path: Path, song) -> None:
    """Player 2's replay holds player 2's steps, as player 1's: ``demo --replay`` reproduces that score."""
    from game.input.events import PanelEvent
    from game.input.replay import ReplaySource
    from game.plays import keep_scores

    chart = song.charts[0]
    app, manual = _app(gl_window, tmp_path, 2.0)
    stray = ReplaySource([PanelEvent(0, int(chart.notes.panel[0]), True, float(chart.notes.time[0]))])  # player 1
    # steps once (on the first note), player 2 plays perfectly
    setup = PlaySetup(song=song, charts=[chart, chart], sources=[AutoplaySource(chart.notes, players=(1,)), stray],
                      clock=FrameSongClock(manual), settings=Settings())
    reports: list[dict] = []
    app.push(GameplayScreen(setup, reports.extend))
    while not reports:
        app.top.update(0.0)
        manual.step()
    ranks = keep_scores(app, song, [chart, chart], reports, setup.events)
    app.pop()
    app.release()
    assert ranks == [2, 1], "player 1's place moves down when player 2 enters above it"
    book = ScoreBook.load(app.services.dirs)
    best, worst = book.top(song, chart)
    assert best.percent == 100.0 and worst.percent < 100.0
    p2 = load_replay(book.replay_path(best)).events
    assert {e.player for e in p2} == {0} and len(p2) == sum(1 for e in setup.events if e.player == 1)
    assert [(e.panel, e.t) for e in load_replay(book.replay_path(worst)).events] == [
        (int(chart.notes.panel[0]), float(chart.notes.time[0]))]
