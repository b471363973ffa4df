"""One clock protocol, one reader of song time a frame, one stamping rule for input, one play builder."""

from __future__ import annotations

import ast
import math
import subprocess
import sys
import time
from pathlib import Path

import pygame
import pytest

from game.audio.music import AudioSongClock, MusicPlayer
from game.chart.library import scan_songs
from game.clock import FrameSongClock, ManualClock, input_time
from game.config import Settings
from game.input.autoplay import AutoplaySource
from game.input.events import PanelEvent
from game.input.keyboard import KeyboardSource
from game.input.replay import Replay, ReplayHeader, ReplaySource
from game.plays import Play, build_play, live_play, replay_play
from game.screens.gameplay import GameplayScreen
from game.services import Services, UserDirs

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def song():
    songs, _ = scan_songs([ROOT / "assets" / "songs"])
    return songs[0]


class CountingClock:
    """A song clock that counts its reads; every read is one frame (1/60 s) later than the last."""

    def __init__(self) -> None:
        self.reads = 0
        self.base = 0.0

    def start(self, start_s: float = 0.0) -> None:
        self.base, self.reads = start_s, 0

    def now(self) -> float:
        self.reads += 1
        return self.base + self.reads / 60.0

    def stop(self) -> None:
        pass


class Polled:
    """An input source that records the times it is polled with."""

    def __init__(self) -> None:
        self.times: list[float] = []

    def poll(self, now: float) -> list[PanelEvent]:
        self.times.append(now)
        return []


def _sources() -> dict[str, ast.Module]:
    return {str(p.relative_to(ROOT)): ast.parse(p.read_text(), str(p)) for p in sorted((ROOT / "game").rglob("*.py"))}


def test_one_clock_protocol_and_the_plain_clocks_live_in_game_clock() -> None:
    protocols, clocks = [], []
    for path, tree in _sources().items():
        for node in ast.walk(tree):
            if not isinstance(node, ast.ClassDef):
                continue
            bases = {getattr(b, "id", getattr(b, "attr", "")) for b in node.bases}
            methods = {f.name for f in node.body if isinstance(f, ast.FunctionDef)}
            if "Protocol" in bases and "now" in methods:
                protocols.append(f"{path}:{node.name}")
            if node.name in ("WallClock", "ManualClock", "FrameSongClock"):
                clocks.append(f"{path}:{node.name}")
    assert protocols == ["game/clock.py:Clock"]
    assert sorted(clocks) == ["game/clock.py:FrameSongClock", "game/clock.py:ManualClock", "game/clock.py:WallClock"]


def test_clock_and_play_modules_need_no_gl_and_no_pygame() -> None:
    code = ("import sys, game.clock, game.plays, game.play; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('OpenGL', 'pygame')))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


def test_a_play_reads_its_song_clock_once_a_frame_and_hands_that_time_down(song) -> None:
    chart = song.charts[0]
    clock, polled = CountingClock(), Polled()
    play = Play(build_play(song, chart, Settings(), clock, [polled, AutoplaySource(chart.notes)]))
    play.start()
    assert clock.reads == 0 and play.t == play.start_s
    frames = 0
    while not play.over:
        before = clock.reads
        snap = play.tick()
        frames += 1
        assert clock.reads == before + 1, "one read of the song clock a frame"
        assert snap.t == play.t == polled.times[-1] == play.start_s + clock.reads / 60.0
        assert play.snapshot is snap
    assert frames == clock.reads and play.t >= play.end_s
    assert play.reports()[0]["judgments"]["W1"] == chart.notes.judged_count()


def test_key_presses_are_stamped_by_the_one_rule(song) -> None:
    """A key press is stamped when it is handled (events carry no time yet), by one read of the song clock."""
    keyboard, clock = KeyboardSource(), CountingClock()
    screen = GameplayScreen(build_play(song, song.charts[0], Settings(), clock, [keyboard], keyboard=keyboard))
    clock.start(10.0)
    screen.handle(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_LEFT))
    assert clock.reads == 1
    screen.handle(pygame.event.Event(pygame.KEYUP, key=pygame.K_LEFT))
    assert clock.reads == 2
    assert [(e.pressed, e.t) for e in keyboard.poll(math.inf)] == [(True, 10.0 + 1 / 60), (False, 10.0 + 2 / 60)]
    assert input_time(clock, object()) == 10.0 + 3 / 60 and screen.play.input_time() == 10.0 + 4 / 60


def test_every_play_is_made_by_build_play() -> None:
    """Live play, replays, the demo and the soak bench all make their play through game.plays.build_play."""
    setups, builders = [], set()
    for path, tree in _sources().items():
        for func in ast.walk(tree):
            if not isinstance(func, ast.FunctionDef):
                continue
            for node in ast.walk(func):
                if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
                    if node.func.id == "PlaySetup":
                        setups.append(f"{path}:{func.name}")
                    elif node.func.id == "build_play":
                        builders.add(f"{path}:{func.name}")
    assert setups == ["game/plays.py:build_play"]
    assert builders == {"game/plays.py:live_play", "game/plays.py:replay_play", "game/commands/demo.py:run_play",
                        "game/bench/soak.py:run_soak", "game/bench/input_stamps.py:replay_judgments"}


class Host:
    """The part of the app a play is built from (game.plays.PlayHost)."""

    def __init__(self, tmp: Path, settings: Settings) -> None:
        self.services = Services(settings=settings, dirs=UserDirs(tmp / "c", tmp / "d"))
        self.music = MusicPlayer(None, 44100, 1024)  # no sound device
        self.notes: list[str] = []

    @property
    def settings(self) -> Settings:
        return self.services.settings

    def notify(self, message: str) -> None:
        self.notes.append(message)


def test_live_and_replay_plays_run_on_the_audio_clock_with_the_players_offset(song, tmp_path: Path) -> None:
    chart = song.charts[1]
    host = Host(tmp_path, Settings(audio_offset_ms=12.5))
    live = live_play(host, song, [chart, chart], "simple", [tmp_path])
    assert live.charts == [chart, chart] and live.stage == "simple" and list(live.stage_dirs) == [tmp_path]
    assert isinstance(live.clock, AudioSongClock) and live.clock.user_offset_ms == 12.5
    assert live.keyboard is not None, "no cameras: the keys drive the simulated feet"
    assert live.frame_timer is time.perf_counter and live.recorder is None
    steps = (PanelEvent(0, 1, True, 2.0), PanelEvent(0, 1, False, 2.1))
    watched = replay_play(host, song, chart, Replay(ReplayHeader.for_chart(song, chart), steps), None, [])
    assert isinstance(watched.clock, AudioSongClock) and watched.clock.user_offset_ms == 12.5
    assert watched.charts == [chart] and watched.keyboard is None and watched.frame_timer is time.perf_counter
    (source,) = watched.sources
    assert isinstance(source, ReplaySource) and source.poll(5.0) == list(steps)
    assert not host.notes and not host.services.messages


def test_scripted_plays_count_song_time_in_frames_of_the_app_clock() -> None:
    manual = ManualClock(30.0)
    clock = FrameSongClock(manual)
    manual.step(7)
    clock.start(-1.5)
    manual.step(3)
    assert clock.now() == -1.5 + 3 / 30.0 and manual.now() == 10 / 30.0
    manual.start(2.0)  # the manual clock itself restarts at the current frame; the frame count runs on
    manual.step(6)
    assert manual.now() == 2.0 + 6 / 30.0 and clock.now() == -1.5 + 9 / 30.0
