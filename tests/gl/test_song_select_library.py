"""Song select over a scanning library, in the real app loop: songs arrive while the player moves (the highlight
stays on its song), the scan's progress is drawn; a listed song whose simfile broke is one line when played, and
the game goes on."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pygame

from game.app import App
from game.bench.library import build_library
from game.chart.library import LibraryScan
from game.chart.song_cache import CACHE_FILE
from game.clock import ManualClock
from game.config import Settings
from game.screens.song_scan import scan_line
from game.screens.song_select import SongSelectScreen
from game.screens.stage_choice import StageChoice
from game.services import Services, UserDirs

TIMEOUT_S = 120.0


def _app(gl_window, tmp_path: Path) -> tuple[App, SongSelectScreen]:
    manual = ManualClock(30.0)
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "config", tmp_path / "data"))
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    select = SongSelectScreen(StageChoice())
    app.push(select)
    return app, select


def _key(key: int) -> pygame.event.Event:
    return pygame.event.Event(pygame.KEYDOWN, key=key, mod=0)


def test_songs_arrive_while_the_player_moves_and_the_highlight_keeps_its_song(gl_window, tmp_path: Path) -> None:
    songs = tmp_path / "Songs"
    build_library(songs, 240)
    app, select = _app(gl_window, tmp_path)
    app.services.load_songs([songs], background=True)
    seen: dict[str, object] = {"lines": set()}
    deadline = time.perf_counter() + TIMEOUT_S

    def hook(app_: App, index: int) -> None:
        line = scan_line(app_.services)
        if line is not None:
            seen["lines"].add(line[0].split(":")[0])
        if select.songs and "held" not in seen and app_.services.scan is not None:
            pygame.event.post(_key(pygame.K_DOWN))  # move while the list is still filling
            seen["moves"] = seen.get("moves", 0) + 1
            if seen["moves"] == 3:
                seen["held"] = index
        if "held" in seen and "song" not in seen and index >= seen["held"] + 2:  # the moves were handled
            seen["song"] = select.songs[select.index]
            seen["scanning"] = app_.services.scan is not None
        if (app_.services.scan is None and "song" in seen) or time.perf_counter() > deadline:
            app_.quit()

    app.frame_hook = hook
    app.run()
    assert app.services.scan is None and len(app.services.songs) == 240
    assert "Reading songs" in seen["lines"] or "Looking for songs..." in seen["lines"]
    assert select.songs[select.index] is seen["song"], "the highlight followed its song as songs arrived"
    print(f"\nhighlight taken while scanning: {seen['scanning']}")
    keys = [(s.folder.parent.name.casefold(), s.title.casefold()) for s in select.songs]
    assert keys == sorted(keys)
    assert (tmp_path / "data" / CACHE_FILE).is_file()


def test_a_listed_song_that_broke_is_one_line_and_song_select_goes_on(gl_window, tmp_path: Path) -> None:
    songs = tmp_path / "Songs"
    build_library(songs, 6)
    LibraryScan([songs], tmp_path / "data" / CACHE_FILE).run()
    app, select = _app(gl_window, tmp_path)
    app.services.load_songs([songs])
    song = select.songs[0]
    st = song.simfile_path.stat()
    song.simfile_path.write_bytes(b"\0 not a simfile".ljust(st.st_size, b" "))  # same size and mtime: still listed
    os.utime(song.simfile_path, ns=(st.st_atime_ns, st.st_mtime_ns))
    frames = {"n": 0}

    def hook(app_: App, index: int) -> None:
        frames["n"] += 1
        if frames["n"] == 2:
            pygame.event.post(_key(pygame.K_RETURN))
        if frames["n"] == 6:
            app_.quit()

    pygame.event.clear()
    app.frame_hook = hook
    app.run()
    lines = [line for line in app.services.messages if str(song.simfile_path) in line]
    assert len(lines) == 1 and "binary data" in lines[0] and "\n" not in lines[0]
    assert app.log[-1] == "SongSelectScreen", app.log
    assert song not in app.services.songs and [b.folder for b in app.services.broken] == [song.folder]
    assert len(app.services.songs) == 5
