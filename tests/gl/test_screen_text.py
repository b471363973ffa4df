"""Every screen that shows user text keeps it in its box: hostile titles, names, grades, dates and messages
(1,500+ characters, lone surrogates, control characters, RTL, emoji) draw inside the screen, no two texts
overlapping, at the smallest and a common resolution."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import pytest

from game.app import App
from game.chart.library import scan_songs
from game.chart.song import BrokenSong
from game.clock import ManualClock
from game.config import Settings
from game.scores import ScoreBook, ScoreEntry
from game.screens import overlay
from game.screens.autochart_prompt import AutochartPromptScreen
from game.screens.base import Frame
from game.screens.options import OptionsScreen
from game.screens.results import ROWS, ResultsScreen
from game.screens.song_select import SongSelectScreen
from game.screens.stage_choice import StageChoice
from game.services import Services, UserDirs
from game.stages import BUNDLED_STAGES

ROOT = Path(__file__).resolve().parents[2]
SIZES = ((800, 600), (1280, 720))
LONG = "W" * 1500
ODD = "\udc8a\udc9fソング \u202eevil\u202c שיר 😀 e\u0301\x00\x07\n" * 60
STAGE_NAME = "s" * 1500


@pytest.fixture(scope="module")
def song():
    songs, _ = scan_songs([ROOT / "assets" / "songs"])
    return dataclasses.replace(songs[0], title=LONG, artist=ODD, stage=STAGE_NAME)


@pytest.fixture
def stages(tmp_path: Path) -> StageChoice:
    """A stage folder whose one stage has a 1,500-character name and title."""
    (tmp_path / "assets" / "models").mkdir(parents=True)
    (tmp_path / "assets" / "stages").mkdir()
    shutil.copy(BUNDLED_STAGES.parent / "models" / "simple_floor.glb", tmp_path / "assets" / "models")
    text = (BUNDLED_STAGES / "simple.toml").read_text()
    text = text.replace('name = "simple"', f'name = "{STAGE_NAME}"')
    text = text.replace(text.split("title = ")[1].split("\n")[0], f'"T{"T" * 1499}"')
    (tmp_path / "assets" / "stages" / "long.toml").write_text(text)
    choice = StageChoice(dirs=[tmp_path / "assets" / "stages"], default=STAGE_NAME)
    assert choice.title(STAGE_NAME) == "T" * 1500
    return choice


def _app(gl_window, tmp_path: Path, song) -> App:
    settings = Settings()
    settings.default_stage = STAGE_NAME
    services = Services(settings=settings, dirs=UserDirs(tmp_path / "c", tmp_path / "d"))
    chart = song.charts[0]
    book = ScoreBook(services.dirs.data)
    entry = ScoreEntry("A" * 2000, 99.5, {"W1": 10 ** 9, "Miss": 10 ** 9}, 12, "2024-05-01T12:00:00." + "1" * 1980,
                       "r.jsonl")
    book.tables[book.key(song, chart)] = [entry, dataclasses.replace(entry, grade=ODD, percent=50.0)]
    book.save()  # the real file: the app reads it back as it would at start
    app = App(window=gl_window, clock=ManualClock(10.0), services=services, step=lambda: None)
    app.services.songs = [song, dataclasses.replace(song, title=ODD, artist=LONG)]
    app.services.broken = [BrokenSong(Path("/songs") / ("\udc8a" * 200 + "x" * 300), "bad " * 700)] * 3
    return app


def _record(frame: Frame) -> list[tuple[str, tuple[int, int, int, int]]]:
    """Wrap ``frame.text.draw``: every (text, rect) drawn is kept."""
    drawn: list[tuple[str, tuple[int, int, int, int]]] = []
    draw = type(frame.text).draw.__get__(frame.text)  # the real method, not an earlier recorder

    def recording(text: str, *args, **kwargs):
        rect = draw(text, *args, **kwargs)
        drawn.append((text, rect))
        return rect

    frame.text.draw = recording
    return drawn


def _check(drawn: list[tuple[str, tuple[int, int, int, int]]], size: tuple[int, int], where: str) -> None:
    width, height = size
    boxes = [(text, rect) for text, rect in drawn if rect[2] > 0]
    for text, (x, y, w, h) in boxes:
        assert x >= 0 and x + w <= width and y >= 0 and y + h <= height, \
            f"{where} {size}: {text[:30]!r} at {(x, y, w, h)} leaves the screen"
    for i, (a, (ax, ay, aw, ah)) in enumerate(boxes):
        for b, (bx, by, bw, bh) in boxes[i + 1:]:
            overlap = min(ax + aw, bx + bw) - max(ax, bx) > 1 and min(ay + ah, by + bh) - max(ay, by) > 1
            assert not overlap, f"{where} {size}: {a[:30]!r} {(ax, ay, aw, ah)} overlaps {b[:30]!r} " \
                                f"{(bx, by, bw, bh)}"


def _frame(app: App, size: tuple[int, int]) -> Frame:
    return dataclasses.replace(app.frame, width=size[0], height=size[1])


def _report(grade: str) -> dict:
    judgments = {key: 10 ** 30 for key, _ in ROWS}
    return {"failed": False, "grade": grade, "score_percent": 99.5, "judgments": judgments, "max_combo": 10 ** 30,
            "timing_error_ms": {"mean": 1e300, "std": 1e300}}


def test_song_select_keeps_hostile_text_in_its_columns(ctx, gl_window, tmp_path: Path, song, stages) -> None:
    app = _app(gl_window, tmp_path, song)
    select = SongSelectScreen(stages)
    app.push(select)
    select.two_players = True
    for index in (0, 1):
        select.index = index
        for size in SIZES:
            frame = _frame(app, size)
            drawn = _record(frame)
            select.draw(frame)
            _check(drawn, size, f"song select, song {index}")
            shown = {text for text, rect in drawn if rect[2] > 0}
            listed = app.services.songs[0]  # as the Song holds them (it may make names printable where they enter)
            assert {listed.title, listed.artist} <= shown and any("T" * 100 in text for text in shown), \
                "the long texts are drawn"
            assert any(text.startswith("A" * 100) for text in shown), "the score's grade is drawn"
    assert not ctx.errors()
    app.release()


def test_results_keep_hostile_text_in_their_columns(ctx, gl_window, tmp_path: Path, song) -> None:
    app = _app(gl_window, tmp_path, song)
    for reports in ([_report("AAAA")], [_report("AAAA"), _report("B")]):
        results = ResultsScreen(ODD + LONG, "Challenge", reports, song=song, chart=song.charts[0], ranks=[1, 2])
        app.push(results)
        for size in SIZES:
            frame = _frame(app, size)
            drawn = _record(frame)
            results.draw(frame)
            _check(drawn, size, f"results for {len(reports)}")
        app.pop()
    assert not ctx.errors()
    app.release()


def test_options_and_autochart_prompt_keep_long_names_in_their_rows(ctx, gl_window, tmp_path: Path, song,
                                                                     stages) -> None:
    app = _app(gl_window, tmp_path, song)
    options = OptionsScreen(stages)
    app.push(options)
    options.index = next(i for i, row in enumerate(options.rows) if getattr(row, "attr", "") == "default_stage")
    options.message = f"Default stage = {STAGE_NAME}{ODD}"
    prompt = AutochartPromptScreen(tmp_path / ("out" + ODD[:200]), lambda ssc: None)
    prompt.app = app
    prompt.text = "/music/" + ODD + LONG + ".ogg"
    prompt.message = "cannot read " + LONG + " " + ODD
    for screen in (options, prompt):
        for size in SIZES:
            frame = _frame(app, size)
            drawn = _record(frame)
            screen.draw(frame)
            _check(drawn, size, type(screen).__name__)
    assert not ctx.errors()
    app.release()


def test_messages_and_the_overlay_stay_on_screen(ctx, gl_window, tmp_path: Path, song) -> None:
    app = _app(gl_window, tmp_path, song)
    for size in SIZES:
        frame = _frame(app, size)
        drawn = _record(frame)
        overlay.draw_messages(frame, [(LONG, 0.0), (ODD, 0.0), ("short", 0.0)], 0.5)
        overlay.draw_overlay(frame, "fps " + LONG)
        for text, (x, y, w, h) in drawn:
            assert x >= 0 and x + w <= size[0], f"{text[:20]!r} at {(x, y, w, h)} leaves the screen {size}"
    assert not ctx.errors()
    app.release()
