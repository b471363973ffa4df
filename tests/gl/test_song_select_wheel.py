"""Song select in the real app loop: typed search (as SDL sends keys: KEYDOWN, then its TEXTINPUT), the sort key,
pack jumps, the banner and the dimmed background drawn from the song folder (a broken and a huge image are one
line each and no image), the music preview through the real MusicPlayer over a recording mixer, and a wheel of
10,000 songs drawn within a frame."""

from __future__ import annotations

import dataclasses
import random
import shutil
import struct
import time
import zlib
from pathlib import Path

import numpy as np
import pygame
import pytest
from PIL import Image

from game.app import App
from game.audio.music import MusicPlayer
from game.audio.preview import PREVIEW_DELAY_S
from game.chart.library import library_key
from game.clock import FrameSongClock, ManualClock
from game.config import Settings
from game.paths import GENERATED_SONGS
from game.screens.song_select import SongSelectScreen
from game.screens.song_select_view import DIMMED, _banner_rect
from game.screens.song_wheel import SORTS
from game.screens.stage_choice import StageChoice
from game.services import Services, UserDirs

FPS = 30.0
BANNER_RGB = (230, 120, 20)
BACKGROUND_RGB = (40, 160, 240)


def _copy_song(root: Path, pack: str, name: str, source: str, title: str, tags: str = "") -> Path:
    folder = root / pack / name
    folder.mkdir(parents=True)
    src = GENERATED_SONGS / source
    text = next(src.glob("*.ssc")).read_text(encoding="utf-8")
    text = text.replace("#TITLE:", f"#TITLE:{title}", 1).replace("#BANNER:;\n", "").replace("#BACKGROUND:;\n", "")
    text = text.replace("#ARTIST:", f"{tags}#ARTIST:", 1)
    (folder / f"{name}.ssc").write_text(text, encoding="utf-8")
    shutil.copy(next(src.glob("*.ogg")), folder / f"{source}.ogg")
    return folder


def _huge_png(path: Path, side: int) -> None:
    """A PNG whose header says ``side`` x ``side`` pixels (a few bytes on disk)."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", side, side, 8, 2, 0, 0, 0))
                     + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b""))


@pytest.fixture
def library(tmp_path: Path) -> Path:
    """Alpha Pack: a song with #BANNER/#BACKGROUND, one with images found by name; Beta: broken and huge images;
    Autochart: a song of a bundled song's name."""
    root = tmp_path / "Songs"
    art = _copy_song(root, "Alpha Pack", "Art", "GearShift", "Art ", "#BANNER:ban.png;\n#BACKGROUND:back.jpg;\n")
    Image.new("RGB", (512, 160), BANNER_RGB).save(art / "ban.png")
    Image.new("RGB", (1920, 1080), BACKGROUND_RGB).save(art / "back.jpg", quality=95)
    named = _copy_song(root, "Alpha Pack", "Named", "NeonArcade", "Named ")
    Image.new("RGB", (418, 164), BANNER_RGB).save(named / "named bn.png")
    Image.new("RGB", (800, 600), BACKGROUND_RGB).save(named / "named-bg.png")
    broken = _copy_song(root, "Beta", "Broken", "NightCircuit", "Broken ", "#BANNER:bad.png;\n#BACKGROUND:huge.png;\n")
    (broken / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00" * 40)
    _huge_png(broken / "huge.png", 30000)
    _copy_song(root, "Autochart", "NightCircuit", "NightCircuit", "")
    return root


class RecordingMixer:
    """pygame.mixer.music as MusicPlayer drives it, each call recorded with the app's UI time."""

    def __init__(self, clock: ManualClock) -> None:
        self.clock = clock
        self.calls: list[tuple[float, str, object]] = []
        self.volume = 1.0
        self.playing = False

    def _log(self, what: str, arg: object = None) -> None:
        self.calls.append((round(self.clock.now(), 4), what, arg))

    def load(self, path: object) -> None:
        self._log("load", Path(path.decode() if isinstance(path, bytes) else path).name)

    def play(self, loops: int = 0, start: float = 0.0) -> None:
        self.playing = True
        self._log("play", start)

    def stop(self) -> None:
        self.playing = False
        self._log("stop")

    def set_volume(self, volume: float) -> None:
        self.volume = volume

    def get_busy(self) -> bool:
        return self.playing

    def get_pos(self) -> int:
        return 0 if self.playing else -1

    def pause(self) -> None:
        pass

    def unpause(self) -> None:
        pass

    def named(self, what: str) -> list[tuple[float, object]]:
        return [(t, arg) for t, name, arg in self.calls if name == what]


def _app(gl_window, tmp_path: Path, roots: list[Path]) -> tuple[App, SongSelectScreen, ManualClock]:
    manual = ManualClock(FPS)
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "config", tmp_path / "data"))
    services.load_songs(roots)
    services.song_clocks = lambda music, offset: FrameSongClock(manual)
    app = App(window=gl_window, clock=manual, services=services, step=manual.step)
    select = SongSelectScreen(StageChoice(off=True))
    app.push(select)
    return app, select, manual


def _drive(app: App, steps: list) -> None:
    """Run the app once through ``steps``: a list of events is posted for the next frame, a number lets that many
    frames pass, a callable is called with the app (its asserts are the test's); the app stops after the last."""
    pygame.event.clear()
    script = list(steps)
    wait = {"n": 0}

    def hook(app_: App, index: int) -> None:
        while True:
            if wait["n"] > 0:
                wait["n"] -= 1
                return
            if not script:
                app_.quit()
                return
            step = script.pop(0)
            if isinstance(step, int):
                wait["n"] = step - 1
            elif callable(step):
                step(app_)
                continue
            else:
                for event in step:
                    pygame.event.post(event)
            return

    app.frame_hook = hook
    app.run()


def _key(key: int, text: str = "", mod: int = 0) -> list[pygame.event.Event]:
    """A key as SDL sends it: its KEYDOWN, then (for a key that types) its TEXTINPUT."""
    events = [pygame.event.Event(pygame.KEYDOWN, key=key, mod=mod, unicode=text, scancode=0)]
    return events + ([pygame.event.Event(pygame.TEXTINPUT, text=text)] if text else [])


def _type(word: str) -> list[list[pygame.event.Event]]:
    return [_key(pygame.key.key_code(ch) if ch != " " else pygame.K_SPACE, ch) for ch in word]


def test_typing_searches_and_escape_clears_the_search_before_it_leaves(ctx, gl_window, tmp_path, library) -> None:
    app, select, _ = _app(gl_window, tmp_path, [library])
    assert [s.title for s in select.songs][:2] == ["Art Gear Shift", "Named Neon Arcade"]

    def found_night(app_: App) -> None:
        assert select.query == "night" and [s.folder.parent.name for s in select.songs] == ["Autochart", "Beta"]
        assert select.song is select.songs[0]

    def kept_its_song(app_: App) -> None:
        assert select.query == "nigh ci" and select.song.title == "Broken Night Circuit"

    def keypad_not_typed(app_: App) -> None:
        assert select.query == "nigh ci" and not select.two_players

    def nothing_found(app_: App) -> None:
        assert select.songs == [] and select.song is None

    def cleared(app_: App) -> None:
        assert select.query == "" and app_.top is select and len(select.songs) == 4
        assert select.song.title == "Broken Night Circuit", "the song found stays highlighted"

    def erased_all(app_: App) -> None:
        assert select.query == ""

    ctrl = pygame.KMOD_CTRL
    _drive(app, [*_type("night"), 1, found_night,
                 _key(pygame.K_DOWN), _key(pygame.K_BACKSPACE), *_type(" ci"), 1, kept_its_song,
                 _key(pygame.K_KP4, "4"), _key(pygame.K_KP_ENTER), _key(pygame.K_KP_ENTER), 1, keypad_not_typed,
                 *_type("zzz"), 1, nothing_found, _key(pygame.K_ESCAPE), 1, cleared,
                 *_type("art"), _key(pygame.K_BACKSPACE, mod=ctrl), 1, erased_all, _key(pygame.K_ESCAPE), 2])
    assert app.log == ["SongSelectScreen"] and not app.stack, "Escape with no search leaves"
    app.release()


def test_space_plays_with_nothing_typed_and_ctrl_keys_open_the_other_screens(ctx, gl_window, tmp_path,
                                                                              library) -> None:
    app, select, _ = _app(gl_window, tmp_path, [library])

    def on(name: str):
        def check(app_: App) -> None:
            assert type(app_.top).__name__ == name and select.query == ""
            if app_.top is not select:
                app_.pop()
        return check

    def no_replay(app_: App) -> None:
        assert app_.top is select and "no scores yet" in app_.services.messages[-1]

    ctrl = pygame.KMOD_CTRL
    _drive(app, [_key(pygame.K_o, "o", ctrl), 1, on("OptionsScreen"), _key(pygame.K_a, mod=ctrl), 1,
                 on("AutochartPromptScreen"), 2, _key(pygame.K_r, mod=ctrl), 1, no_replay,
                 _key(pygame.K_SPACE, " "), 1, on("GameplayScreen"), 1])
    assert app.log == ["SongSelectScreen", "OptionsScreen", "AutochartPromptScreen", "GameplayScreen"]
    app.release()


def test_the_sort_key_turns_every_sort_and_the_highlight_stays_on_its_song(ctx, gl_window, tmp_path,
                                                                             library) -> None:
    app, select, _ = _app(gl_window, tmp_path, [library])
    seen: list[str] = []
    held: dict[str, object] = {}

    def on_beta(app_: App) -> None:
        held["song"] = select.song
        assert select.song.folder.parent.name == "Beta" and select.wheel.labels == ["Alpha Pack", "Autochart", "Beta"]

    def sorted_again(app_: App) -> None:
        seen.append(select.sort)
        assert select.song is held["song"], select.sort

    def back(app_: App) -> None:
        assert select.sort == SORTS[-1]

    turns = [step for _ in SORTS for step in (_key(pygame.K_F2), 1, sorted_again)]
    _drive(app, [_key(pygame.K_PAGEDOWN), _key(pygame.K_PAGEDOWN), 1, on_beta, *turns,
                 _key(pygame.K_F2, mod=pygame.KMOD_SHIFT), 1, back, _key(pygame.K_PAGEUP), _key(pygame.K_PAGEUP),
                 _key(pygame.K_PAGEUP), 1])
    assert seen == [*SORTS[1:], SORTS[0]]
    assert select.index == 0
    app.release()


def test_the_banner_and_the_background_are_drawn_and_broken_ones_are_one_line(ctx, gl_window, tmp_path,
                                                                              library) -> None:
    app, select, _ = _app(gl_window, tmp_path, [library])
    w, h = gl_window.size
    x, y, bw, bh = _banner_rect(app.frame)
    frames: dict[str, np.ndarray] = {}

    def shot(app_: App) -> None:
        frames[select.song.folder.name] = gl_window.read_rgb()

    steps = []
    for _ in range(4):  # Art, Named (Alpha Pack), NightCircuit (Autochart), Broken (Beta)
        steps += [1, shot, _key(pygame.K_DOWN)]
    _drive(app, [*steps, _key(pygame.K_UP), _key(pygame.K_DOWN), 2])
    assert set(frames) == {"Art", "Named", "NightCircuit", "Broken"}
    for name in ("Art", "Named"):
        frame = frames[name].astype(int)
        assert np.abs(frame[int(y + bh / 2), int(x + bw / 2)] - BANNER_RGB).max() <= 3, f"{name}: the banner"
        dimmed = np.array(BACKGROUND_RGB) * np.array(DIMMED[:3])
        assert np.abs(frame[h // 2, 2] - dimmed).max() <= 4, f"{name}: the background, dimmed, at the edge"
    for name in ("NightCircuit", "Broken"):  # no art: the title in the banner box, the plain background
        frame = frames[name].astype(int)
        assert np.abs(frame[int(y + bh / 2), int(x + bw / 2)] - BANNER_RGB).max() > 60
        assert frame[h // 2, 2].max() < 30
    lines = [m for m in app.services.messages if "Broken" in m]
    assert len(lines) == 2 and all("\n" not in m and m.endswith("not shown") for m in lines), lines
    assert any("bad.png: the banner is not a readable image" in m for m in lines)
    assert any("huge.png: the background" in m and "budget" in m for m in lines)
    art = [o for o in ctx.live_objects() if getattr(o, "label", "").startswith("song ")]
    assert not art, "the banner and background textures are released when song select is left"
    app.release()


def test_the_preview_plays_fades_loops_and_stops_for_the_play_and_the_way_back(ctx, gl_window, tmp_path,
                                                                              library) -> None:
    app, select, manual = _app(gl_window, tmp_path, [library])
    mixer = RecordingMixer(manual)
    app.services.music = MusicPlayer(mixer, 44100, 1024)
    app.services.settings = dataclasses.replace(app.services.settings, volume=0.5)
    song = select.song
    seen: dict[str, int] = {}

    def started(app_: App) -> None:
        (start_t, start), = mixer.named("play")
        assert start == pytest.approx(song.sample_start) and mixer.named("load")[0][1] == song.music_path.name
        assert PREVIEW_DELAY_S <= start_t <= PREVIEW_DELAY_S + 2 / FPS, "after the highlight rested"
        assert mixer.volume == pytest.approx(0.5), "faded in to the set volume"

    def fading_out(app_: App) -> None:
        assert 0.0 < mixer.volume < 0.5, "fading out before the sample's end"

    def looped(app_: App) -> None:
        assert len(mixer.named("play")) == 2 and len(mixer.named("load")) == 1, "looped from the sample start"

    def moved(app_: App) -> None:
        assert mixer.calls[-1][1] == "stop" and mixer.volume == pytest.approx(0.5), "moving stops it, volume back"

    def next_one(app_: App) -> None:
        assert mixer.named("load")[-1][1] == select.song.music_path.name
        seen["plays"] = len(mixer.named("play"))

    def playing(app_: App) -> None:
        assert type(app_.top).__name__ == "GameplayScreen"
        gameplay_load = [i for i, (_, what, _) in enumerate(mixer.calls) if what == "load"][-1]
        assert mixer.calls[gameplay_load - 1][1] == "stop", "the preview stopped before the play loaded its music"
        assert mixer.volume == pytest.approx(0.5)
        app_.pop()

    def again(app_: App) -> None:
        assert app_.top is select and len(mixer.named("play")) == seen["plays"] + 1, "back, it plays again"

    _drive(app, [int(FPS * 2), started, round(FPS * (song.sample_length - 3.0)), fading_out, round(FPS * 1.5),
                 looped, _key(pygame.K_DOWN), 1, moved, int(FPS), next_one, _key(pygame.K_RETURN), 1, playing,
                 int(FPS), again, _key(pygame.K_ESCAPE), 2])
    assert mixer.calls[-1][1] == "stop" and not app.stack
    app.release()


def test_a_wheel_of_10000_songs_is_built_and_drawn_within_a_frame(ctx, gl_window, tmp_path, library) -> None:
    app, select, _ = _app(gl_window, tmp_path, [library])
    base = app.services.songs
    rng = random.Random(5)
    words = ["night", "circuit", "neon", "arcade", "gear", "shift", "love", "dance", "star", "fire", "heart",
             "rain", "sky", "blue"]
    songs = [dataclasses.replace(base[i % len(base)], title=f"{' '.join(rng.sample(words, 3)).title()} {i}",
                                 folder=Path(f"/many/Pack {i // 100:03d}/Song {i:05d}")) for i in range(10_000)]
    keys = [library_key(s, s.folder.parent.name) for s in songs]
    order = sorted(range(len(songs)), key=keys.__getitem__)
    app.services.songs, app.services.song_keys = [songs[i] for i in order], [keys[i] for i in order]
    app.services.generation += 1
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    assert len(select.songs) == 10_000
    timings["build (pack)"] = time.perf_counter() - t0
    for what, events in (("search 'ni'", [pygame.event.Event(pygame.TEXTINPUT, text="ni")]),
                         ("sort by title", [pygame.event.Event(pygame.KEYDOWN, key=pygame.K_F2, mod=0)])):
        t0 = time.perf_counter()
        for event in events:
            select.handle(event)
        timings[what] = time.perf_counter() - t0
    draws = []
    for i in range(60):
        select.handle(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_DOWN, mod=0))
        t0 = time.perf_counter()
        select.update(i / FPS)
        ctx.begin_frame()
        select.draw(app.frame)
        draws.append(time.perf_counter() - t0)
    timings["draw, moving (median)"] = sorted(draws)[len(draws) // 2]
    print("\n10,000 songs: " + ", ".join(f"{k} {v * 1e3:.1f} ms" for k, v in timings.items()))
    assert len(select.songs) > 1000 and select.sort == "title"
    assert timings["draw, moving (median)"] < 0.05 and max(timings.values()) < 0.5
    app.pop()
    app.release()


def test_art_decoded_in_a_thread_comes_a_frame_later_and_songs_scrolled_past_are_skipped(ctx, tmp_path) -> None:
    from game.screens.song_art import SongArt

    paths = []
    for i in range(12):
        paths.append(tmp_path / f"bg{i}.png")
        Image.new("RGB", (1600, 900), (i * 20, 80, 160)).save(paths[-1])
    bad = tmp_path / "bad.jpg"
    bad.write_bytes(b"\xff\xd8\xff not a jpeg")
    art = SongArt(threaded=True)
    for path in paths:  # one song after another, a frame each: only the latest waits to be decoded
        assert art.texture(ctx, path, "background") is None
    assert len(art._decoding) <= 2, "the songs scrolled past were dropped from the queue"
    deadline = time.perf_counter() + 20
    texture = None
    while texture is None and time.perf_counter() < deadline:
        art.poll(ctx)
        texture = art.texture(ctx, paths[-1], "background")
        time.sleep(0.01)
    assert texture is not None and texture.size == (1600, 900)
    assert art.texture(ctx, bad, "banner") is None
    lines: list[str] = []
    while not lines and time.perf_counter() < deadline:
        lines = art.poll(ctx)
        time.sleep(0.01)
    assert len(lines) == 1 and "bad.jpg: the banner is not a readable image" in lines[0]
    assert art.texture(ctx, bad, "banner") is None and art.poll(ctx) == [], "said once, not asked again"
    art.release()
    assert texture.released
