"""Issue 16, rule 10, measured on the pixels: a real play drawn by the real TrackView on the offscreen context.

A chart of red quarter-note arrows in the left column every two beats, through BPM changes (120, 240, 90) and a
stop. With a CMod the arrows' gaps are proportional to the time between them and each arrow rises at one constant
speed, C/60 x 64 pixels a second at StepMania's 480-pixel height (scaled to the frame); with an XMod the gaps are
proportional to beats instead.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from game.app import App
from game.chart.loader import load_song
from game.chart.scroll import pixels_per_spacing
from game.clock import FrameSongClock, ManualClock
from game.config import Settings
from game.input.autoplay import AutoplaySource
from game.plays import PlaySetup
from game.screens.gameplay import GameplayScreen
from game.screens.track_view import TrackLayout
from game.services import Services, UserDirs
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, write_song

FPS = 12.0
BEATS = list(range(0, 26, 2))  # left-column taps; 4ths are drawn red


def _song(root: Path):
    notes = note_rows([(b, 0, "1") for b in BEATS], min_measures=7)
    text = sm_text([ChartSpec(notes)], BPMS="0=120,8=240,16=90", STOPS="12=0.5")
    return load_song(write_song(root, "Changes", text, audio_seconds=1.0))


def _red_runs(column: np.ndarray, first: int) -> list[float]:
    """Centres (rows) of the runs of arrow-red pixels down one pixel column, from row ``first`` on, leaving out
    runs cut by the frame's bottom edge."""
    r, g, b = column[:, 0].astype(int), column[:, 1].astype(int), column[:, 2].astype(int)
    red = (r > 150) & (g < 120) & (b < 120)
    red[:first] = False
    rows = np.flatnonzero(red)
    if not rows.size:
        return []
    runs = np.split(rows, np.flatnonzero(np.diff(rows) > 1) + 1)
    return [float(run.mean()) for run in runs if run[-1] < len(column) - 1 and len(run) >= 4]


def _play(gl_window, tmp_path: Path, speed: str) -> tuple[list[tuple[float, list[float]]], TrackLayout, object]:
    """Every frame of the song at ``speed``: (song time shown, centres of the red arrows in the left column)."""
    song = _song(tmp_path / "songs")
    chart = song.charts[0]
    manual = ManualClock(FPS)
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "c", tmp_path / "d"))
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    setup = PlaySetup(song=song, charts=[chart], sources=[AutoplaySource(chart.notes)], clock=FrameSongClock(manual),
                      settings=Settings(speed_p1=speed))
    screen = GameplayScreen(setup)
    layout = TrackLayout(app.frame, 0, 1)
    x = int(round(layout.x[0]))
    first = int(layout.receptor_y + layout.arrow)  # below the receptors (and the HUD text above them)
    frames: list[tuple[float, list[float]]] = []

    def grab(app_: App, index: int) -> None:
        frames.append((screen.t, _red_runs(gl_window.read_rgb()[:, x], first)))

    app.frame_hook = grab
    app.push(screen)
    app.run(max_frames=int(12.5 * FPS))
    app.release()
    return frames, layout, chart


@pytest.fixture(scope="module")
def cmod(gl_window, tmp_path_factory):
    return _play(gl_window, tmp_path_factory.mktemp("cmod"), "C100")


def test_cmod_gaps_are_proportional_to_time(cmod) -> None:
    frames, layout, chart = cmod
    px_per_s = 100.0 / 60.0 * layout.spacing  # 42.7 px a second on the 192-pixel-high test frame
    assert layout.spacing == pixels_per_spacing(192) == 25.6
    times = chart.notes.time
    checked = 0
    for t, rows in frames:
        expected = layout.receptor_y + (times - t) * px_per_s
        for row in rows:
            note = int(np.argmin(np.abs(expected - row)))
            assert abs(expected[note] - row) < 1.5, (t, row, expected[note])
            checked += 1
        for above, below in zip(rows, rows[1:], strict=False):
            a = int(np.argmin(np.abs(expected - above)))
            b = int(np.argmin(np.abs(expected - below)))
            gap_s = times[b] - times[a]
            assert abs((below - above) - gap_s * px_per_s) < 2.5, (t, above, below, gap_s)
    assert checked > 150, "too few arrows measured"
    gaps = {round(float(times[i + 1] - times[i]), 3) for i in range(len(times) - 1)}
    assert gaps == {0.5, 1.0, 1.333}  # the BPM changes and the stop made the time gaps differ: 21, 43 and 57 px


def test_cmod_arrows_rise_at_one_constant_speed_through_bpm_changes_and_the_stop(cmod) -> None:
    frames, layout, chart = cmod
    px_per_s = 100.0 / 60.0 * layout.spacing
    times = chart.notes.time
    speeds = []
    for note in range(len(times)):
        track = []
        for t, rows in frames:
            expected = layout.receptor_y + (times[note] - t) * px_per_s
            near = [r for r in rows if abs(r - expected) < 6.0]
            if near:
                track.append((t, near[0]))
        if len(track) >= 8:
            t_a, y_a = np.array(track).T
            slope, intercept = np.polyfit(t_a, y_a, 1)
            assert np.abs(y_a - (slope * t_a + intercept)).max() < 1.0, f"note {note} does not move steadily"
            speeds.append(-slope)
    assert len(speeds) >= 10
    np.testing.assert_allclose(speeds, px_per_s, rtol=0.01)  # every arrow, before and after each change


def test_an_xmod_spaces_the_same_arrows_by_beats(gl_window, tmp_path: Path) -> None:
    """The control: at 1x the gaps are 2 beats x 25.6 px whatever the BPM, unlike the CMod's."""
    frames, layout, _ = _play(gl_window, tmp_path, "1x")
    gaps = [b - a for _, rows in frames for a, b in zip(rows, rows[1:], strict=False)]
    assert len(gaps) > 40
    np.testing.assert_allclose(gaps, 2 * layout.spacing, atol=1.5)


def test_each_player_chooses_a_speed_on_song_select_and_in_the_options(ctx, gl_window, tmp_path: Path) -> None:
    """F5/F6 step player 1's/2's speed (Shift: slower), F7/F8 turn it to the next kind; saved at once, and the
    play's track scrolls each player at their own mod. In the options, Left/Right step it and Enter turns it."""
    import tomllib

    import pygame

    from game.audio.music import MusicPlayer
    from game.screens.option_rows import SpeedRow
    from game.screens.options import OptionsScreen
    from game.screens.song_select import SongSelectScreen
    from game.screens.stage_choice import StageChoice

    manual = ManualClock(10.0)
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "config", tmp_path / "data"))
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    app.services.songs = [_song(tmp_path / "songs")]
    app.services.music = MusicPlayer(None, 44100, 1024)
    select = SongSelectScreen(StageChoice(off=True))
    app.push(select)

    def press(key: int, mod: int = 0) -> None:
        select.handle(pygame.event.Event(pygame.KEYDOWN, key=key, mod=mod))

    for key, mod in ((pygame.K_F5, 0), (pygame.K_F5, 0), (pygame.K_F5, pygame.KMOD_LSHIFT), (pygame.K_F8, 0),
                     (pygame.K_F6, 0), (pygame.K_KP_ENTER, 0)):
        press(key, mod)
    assert (app.settings.speed_p1, app.settings.speed_p2) == ("2.25x", "C410")
    assert select.speed_line() == "Speed P1 2.25x   P2 C410"
    saved = tomllib.loads((tmp_path / "config" / "settings.toml").read_text())
    assert saved == {"speed_p1": "2.25x", "speed_p2": "C410"}
    press(pygame.K_RETURN)
    play = app.top
    assert isinstance(play, GameplayScreen)
    assert [str(m) for m in play.view.mods] == ["2.25x", "C410"]
    app.pop()

    options = OptionsScreen(StageChoice(off=True))
    app.push(options)
    options.index = next(i for i, r in enumerate(options.rows) if r == SpeedRow(0))
    for key in (pygame.K_RIGHT, pygame.K_RETURN, pygame.K_RIGHT):
        options.handle(pygame.event.Event(pygame.KEYDOWN, key=key, mod=0))
    assert app.settings.speed_p1 == "C510"  # 2.5x is C500 at 200 BPM, then 10 BPM faster
    app.pop()
    app.pop()
    app.release()
    assert tomllib.loads((tmp_path / "config" / "settings.toml").read_text())["speed_p1"] == "C510"
