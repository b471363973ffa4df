"""The tour's leg runner on the real app loop: crashes, lost ways and bad frames are reported, never hidden."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygame
from PIL import Image

from game.config import Settings
from game.screens import ui
from game.screens.stage_choice import StageChoice
from game.screens.title import TitleScreen
from game.services import Services, UserDirs
from game.tour.record import TourClock, TourRecord
from game.tour.runner import run_leg
from tests.conftest import GL_TEST_SIZE


def _run(gl_window, tmp_path: Path, *legs) -> TourRecord:
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "c", tmp_path / "d"))
    clock = TourClock(30.0)
    services.song_clocks = clock.song_clock
    record = TourRecord(out=tmp_path, size=GL_TEST_SIZE)
    for name, script in legs:
        run_leg(gl_window, services, clock, name, script, record, StageChoice())
    return record


def _to_song_select_and_back(d):
    yield from d.key(pygame.K_RETURN)
    yield from d.expect("SongSelectScreen")
    yield from d.key(pygame.K_ESCAPE)
    yield from d.expect("TitleScreen")
    yield from d.key(pygame.K_ESCAPE)


def test_a_leg_walks_the_real_screens_and_writes_a_png_per_visit(ctx, gl_window, tmp_path: Path) -> None:
    before = len(ctx.live_objects())
    record = _run(gl_window, tmp_path, ("walk", _to_song_select_and_back))
    leg = record.legs[0]
    assert leg["error"] is None and record.ok, leg
    assert leg["screens"] == ["TitleScreen", "SongSelectScreen"]
    assert record.visits == ["TitleScreen", "SongSelectScreen", "TitleScreen"]
    assert [name.split("-", 1)[1] for name in record.pngs] == ["walk-TitleScreen.png", "walk-SongSelectScreen.png",
                                                              "walk-TitleScreen.png"]
    image = np.asarray(Image.open(tmp_path / record.pngs[1]))
    assert image.shape == (GL_TEST_SIZE[1], GL_TEST_SIZE[0], 3) and image.max() > 200  # text was drawn
    assert len(ctx.live_objects()) == before  # the app's text and batch were released with the leg


def test_a_crash_is_reported_with_its_traceback_and_the_next_leg_still_runs(ctx, gl_window, tmp_path: Path,
                                                                           monkeypatch) -> None:
    draw = TitleScreen.draw

    def crashing(self, frame) -> None:
        draw(self, frame)
        if self.t > 0.1:
            raise ValueError("the title cannot be drawn")

    monkeypatch.setattr(TitleScreen, "draw", crashing)

    def wait(d):
        yield from d.frames(100)

    record = _run(gl_window, tmp_path, ("crash", wait))
    monkeypatch.setattr(TitleScreen, "draw", draw)
    record_after = _run(gl_window, tmp_path / "next", ("walk", _to_song_select_and_back))
    error = record.legs[0]["error"]
    assert error["kind"] == "crash" and error["type"] == "ValueError" and error["screen"] == "TitleScreen"
    assert "crashing" in "\n".join(error["traceback"]) and error["traceback"][-1].endswith("cannot be drawn")
    assert not record.ok and record.legs[0]["frames"] == 4  # frames 0.0 .. 0.1 drawn, the 5th raised
    assert record_after.ok


def test_a_screen_that_does_not_come_is_a_lost_way(ctx, gl_window, tmp_path: Path) -> None:
    def lost(d):
        yield from d.key(pygame.K_RETURN)
        yield from d.expect("ResultsScreen", limit=5)

    record = _run(gl_window, tmp_path, ("lost", lost))
    error = record.legs[0]["error"]
    assert error["kind"] == "lost" and "expected the ResultsScreen, found the SongSelectScreen" in error["message"]
    assert not record.ok


def test_a_blank_frame_is_counted_as_bad(ctx, gl_window, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setattr(TitleScreen, "draw", lambda self, frame: ui.clear(frame, ui.BACKGROUND))

    def quit_(d):
        yield from d.frames(2)
        yield from d.key(pygame.K_ESCAPE)

    record = _run(gl_window, tmp_path, ("blank", quit_))
    assert record.legs[0]["error"] is None and not record.ok
    assert len(record.bad_frames) == 3 and "one flat colour" in record.bad_frames[0]["problems"][0]
