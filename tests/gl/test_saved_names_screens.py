"""A library of Shift-JIS named song folders through the real screens: song select draws the names, a play is
kept in the score book, its replay is watched, every frame is drawn and finite."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pygame

from game.app import App
from game.audio.music import MusicPlayer
from game.chart.library import scan_songs
from game.clock import FrameSongClock, ManualClock
from game.config import Settings
from game.input.autoplay import AutoplaySource
from game.input.replay import load_replay
from game.scores import ScoreBook
from game.screens.gameplay import GameplayScreen
from game.screens.results import ResultsScreen
from game.screens.song_select import SongSelectScreen
from game.screens.stage_choice import StageChoice
from game.services import Services, UserDirs
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, stream
from tests.unit.test_saved_names import BROKEN, NAME, RAW, bytes_folder, put_silence


def _library(root: Path) -> Path:
    root.mkdir()
    pack = bytes_folder(root, "パック".encode("cp932"))  # the pack folder too
    good = bytes_folder(pack, RAW)
    (good / "chart.sm").write_text(sm_text([ChartSpec(note_rows(stream(6)), "Hard", 7)], TITLE=None,
                                           ARTIST=None))
    put_silence(good)
    broken = bytes_folder(pack, BROKEN)
    (broken / "chart.sm").write_text("#TITLE:x;\n#NOTES:\n dance-single:\n")
    return root


def _enter(screen, key: int = pygame.K_RETURN) -> None:
    screen.handle(pygame.event.Event(pygame.KEYDOWN, key=key, mod=0))


def _draw(app: App, gl_window: object, frames: list[np.ndarray]) -> None:
    """Draw the top screen once, as the loop does (``App.run`` would empty the stack when it ends)."""
    app.window.ctx.begin_frame()
    app.top.draw(app.frame)
    frames.append(gl_window.read_rgb())


def _play_to_the_end(app: App, manual: ManualClock, play: GameplayScreen, frames: list[np.ndarray]) -> None:
    play.setup.clock = FrameSongClock(manual)  # exact song time instead of the (silent) audio clock
    play.setup.clock.start(play.start_s)
    while app.top is play:
        play.update(0.0)
        if app.top is play:
            _draw(app, play.app.window, frames)
        manual.step()


def test_a_shift_jis_library_is_shown_played_kept_and_replayed(ctx, gl_window, tmp_path: Path) -> None:
    songs, broken = scan_songs([_library(tmp_path / "songs")])
    assert len(songs) == len(broken) == 1 and songs[0].title == NAME
    manual = ManualClock(4.0)
    dirs = UserDirs(tmp_path / "config", tmp_path / "data")
    services = Services(settings=Settings(), dirs=dirs, songs=songs, broken=broken)
    services.music = MusicPlayer(None, 44100, 1024)
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    frames: list[np.ndarray] = []
    select = SongSelectScreen(StageChoice(off=True))
    app.push(select)
    _draw(app, gl_window, frames)  # the names and the broken song's line
    _enter(select)
    play = app.top
    assert isinstance(play, GameplayScreen)
    play.setup.sources = [AutoplaySource(songs[0].charts[0].notes)]
    _play_to_the_end(app, manual, play, frames)
    results = app.top
    assert isinstance(results, ResultsScreen) and results.ranks == [1]
    _draw(app, gl_window, frames)
    book = ScoreBook.load(dirs)  # kept under the real folder names, read back
    (entry,) = book.top(songs[0], songs[0].charts[0])
    assert entry.grade == "AAAA" and not book.warnings
    assert os.fsencode(load_replay(book.replay_path(entry)).header.song) == RAW
    _enter(results, pygame.K_r)  # watch it
    watch = app.top
    assert isinstance(watch, GameplayScreen), [line for line, _ in app.notes]
    _play_to_the_end(app, manual, watch, frames)
    assert app.top is results
    assert watch.session.report(0)["judgments"]["W1"] == songs[0].charts[0].notes.judged_count()
    app.frame_hook = lambda app_, index: frames.append(gl_window.read_rgb())
    app.run(max_frames=app.frames + 1)
    app.release()
    assert len(frames) > 10 and all(f.any() for f in frames), len(frames)
    for line, _ in app.notes:
        line.encode("utf-8")  # every message printable
