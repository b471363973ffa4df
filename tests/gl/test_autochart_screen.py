"""Charting a music file from song select, in the real app loop: type a path, the worker thread charts it while
frames keep coming, the new song is listed in order and selected; bad files and Escape are handled."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pygame
import pytest
import soundfile as sf
from PIL import Image

from game.app import App
from game.audio.beat_testset import make_case
from game.chart.library import scan_songs
from game.clock import ManualClock
from game.commands.autochart import DEFAULT_OUT
from game.config import Settings
from game.screens.autochart_prompt import AutochartJob, AutochartPromptScreen
from game.screens.song_select import SongSelectScreen
from game.screens.stage_choice import StageChoice
from game.services import Services, UserDirs

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = ROOT / "assets" / "songs"
TIMEOUT_S = 240.0  # a fresh venv compiles librosa's numba kernels on the first call (~1 min here), then ~5 s
DIFFICULTIES = ["Beginner", "Easy", "Medium", "Hard", "Challenge"]


@pytest.fixture(scope="module")
def drums(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """22 s of synthesized drums and bass at 128 BPM, as an OGG file with a space in its name."""
    case = make_case("drums_128")
    path = tmp_path_factory.mktemp("home") / "music" / "Drum Loop.ogg"
    path.parent.mkdir()
    sf.write(path, case.audio.samples, case.audio.sr, format="OGG", subtype="VORBIS")
    return path


def _app(gl_window, tmp_path: Path) -> tuple[App, SongSelectScreen]:
    manual = ManualClock(30.0)
    songs, broken = scan_songs([BUNDLED])
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "c", tmp_path / "d"), songs=songs,
                        broken=broken, song_roots=[BUNDLED, tmp_path / "Songs"])
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    select = SongSelectScreen(StageChoice(), autochart_out=tmp_path / "Songs" / "Autochart")
    app.push(select)
    return app, select


def _key(key: int, mod: int = 0) -> pygame.event.Event:
    return pygame.event.Event(pygame.KEYDOWN, key=key, mod=mod)


def _typed(text: str) -> pygame.event.Event:
    return pygame.event.Event(pygame.TEXTINPUT, text=text)


Step = list[pygame.event.Event] | Callable[[App], bool]


def _drive(app: App, steps: list[Step], shots: dict[str, np.ndarray] | None = None) -> tuple[object, int]:
    """Run the app through ``steps``: a list of events is posted for the next frame; a predicate holds the
    script until it is true (frames keep coming). Returns the top screen of the last frame and the frames."""
    pygame.event.clear()
    script = list(steps)
    deadline = time.perf_counter() + TIMEOUT_S
    last: list[object] = [None]

    def hook(app_: App, index: int) -> None:
        last[0] = top = app_.top
        if shots is not None and isinstance(top, AutochartPromptScreen):
            shots["running" if top.job is not None else "prompt"] = app_.window.read_rgb()
        while script and callable(script[0]) and script[0](app_):
            script.pop(0)
        if not script or time.perf_counter() > deadline:
            app_.quit()
        elif not callable(script[0]):
            for event in script.pop(0):
                pygame.event.post(event)

    app.frame_hook = hook
    frames = app.run()
    return last[0], frames


def test_a_typed_path_is_charted_listed_in_order_and_selected(ctx, gl_window, tmp_path: Path, drums: Path,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HOME", str(drums.parent.parent))
    app, select = _app(gl_window, tmp_path)
    before = len(app.services.songs)
    shots: dict[str, np.ndarray] = {}
    # Ctrl+A, then a TEXTINPUT "a" in the same frame: that letter must end up neither in the search nor the path.
    steps: list[Step] = [[_key(pygame.K_a, pygame.KMOD_CTRL), _typed("a")], [_typed("~/music/Drum Loo")], [_typed("x")],
                         [_key(pygame.K_BACKSPACE)], [_typed("p.ogg")], [], [_key(pygame.K_RETURN)],
                         lambda a: a.top is select]
    t0 = time.perf_counter()
    top, frames = _drive(app, steps, shots)
    elapsed = time.perf_counter() - t0
    assert top is select, f"still on {type(top).__name__} after {elapsed:.1f} s: {app.services.messages}"
    assert frames > len(steps) + 5, "frames kept coming while the chart was made"
    songs = app.services.songs
    assert len(songs) == before + 1
    song = songs[select.index]
    assert song.title == "Drum Loop" and select.chart_index == 0
    assert [c.difficulty for c in song.charts] == DIFFICULTIES
    assert all(len(c.notes) > 0 for c in song.charts)
    assert song.folder == tmp_path / "Songs" / "Autochart" / "Drum Loop"
    rescanned, _ = scan_songs([BUNDLED, tmp_path / "Songs"])
    assert [s.folder for s in songs] == [s.folder for s in rescanned], "the library's order"
    assert any("charted Drum Loop: 5 charts" in line for line in app.services.messages)
    for name in ("prompt", "running"):
        Image.fromarray(shots[name]).save(tmp_path / f"autochart_{name}.png")
    assert not np.array_equal(shots["prompt"], shots["running"]), "the progress bar is drawn"
    select.add_song(song.simfile_path)  # charted again: replaced, not listed twice
    assert len(app.services.songs) == before + 1 and app.services.songs[select.index].folder == song.folder
    app.release()


def test_a_file_that_is_not_audio_gives_one_line_and_no_song(ctx, gl_window, tmp_path: Path) -> None:
    bad = tmp_path / "notes.ogg"
    bad.write_text("this is not audio\n")
    app, select = _app(gl_window, tmp_path)
    before = [s.folder for s in app.services.songs]
    prompts: list[AutochartPromptScreen] = []

    def failed(app_: App) -> bool:
        prompts.append(app_.top)
        return app_.top.job is None and bool(app_.top.message)

    steps: list[Step] = [[_key(pygame.K_a, pygame.KMOD_CTRL)], [_typed(str(bad))], [_key(pygame.K_RETURN)], [], failed,
                         [_key(pygame.K_ESCAPE)], lambda a: a.top is select]
    top, _ = _drive(app, steps)
    message = prompts[-1].message
    assert message.startswith(f"autochart: {bad}: not an audio file") and "\n" not in message
    assert app.services.messages == [message]
    assert top is select and [s.folder for s in app.services.songs] == before
    assert not (tmp_path / "Songs").exists()
    app.release()


def test_escape_while_charting_cancels_and_writes_nothing(ctx, gl_window, tmp_path: Path, drums: Path) -> None:
    app, select = _app(gl_window, tmp_path)
    jobs: list[AutochartJob] = []

    def running(app_: App) -> bool:
        jobs.append(app_.top.job)
        return jobs[-1] is not None

    steps: list[Step] = [[_key(pygame.K_a, pygame.KMOD_CTRL)], [_typed(str(drums))], [_key(pygame.K_RETURN)], [],
                         running, [_key(pygame.K_ESCAPE)], [], lambda a: True]
    top, _ = _drive(app, steps)
    assert top is select, "Escape returned at once"
    job = jobs[-1]
    assert job.wait(TIMEOUT_S) and job.error == f"autochart: {drums}: cancelled" and job.result is None
    assert not (tmp_path / "Songs" / "Autochart" / "Drum Loop" / "Drum Loop.ssc").exists()
    assert any("cancelled" in line for line in app.services.messages)
    app.release()


def test_song_select_writes_where_the_command_does(tmp_path: Path) -> None:
    assert SongSelectScreen(StageChoice()).autochart_out == DEFAULT_OUT
