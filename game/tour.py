"""The ``tour`` command: a scripted walk through every screen of the game, headless.

The real App loop runs the real screens, from the title screen, on one manual clock (UI and song time) with
dummy audio; the scripts of :mod:`game.tour_script` drive them with pygame key and text events posted into
the app's own event path, one leg at a time (each leg a fresh App from the title screen, so a crash in one
does not hide the others). Every frame is read back and checked (full size, not one flat colour, no GL
error); a PNG is written on each screen visit (and every ``--every`` frames) and ``tour.json`` tells the
screens reached, the frames, the messages shown and any crash with its traceback. Exit 0 only when no leg
crashed or lost its way and every frame was sound.
"""

from __future__ import annotations

import argparse
import json
import os
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from game.app import App
    from game.audio.music import MusicPlayer
    from game.render.window import Window
    from game.services import Services

__all__ = ["TourClock", "TourError", "add_tour_parser", "cmd_tour", "run_tour"]

DEFAULT_SIZE = (640, 360)
LEG_FRAME_LIMIT = 6000  # a leg still running after this many frames has lost its way
TRACEBACK_LINES = 8  # the innermost frames of the project's code in a crash's traceback, kept in the report


class TourError(RuntimeError):
    """A leg did not find the screen its script expected (the tour lost its way; no crash)."""


class TourClock:
    """The tour's one clock, UI and song time: whole frames of a step the script may change (fast-forward)."""

    def __init__(self, fps: float) -> None:
        self.normal_dt = self.dt = 1.0 / fps
        self._base = 0.0
        self._frames = 0

    def now(self) -> float:
        return self._base + self._frames * self.dt

    def step(self) -> None:
        self._frames += 1

    def set_step(self, dt: float | None) -> None:
        """From now on each frame advances ``dt`` seconds (None: the normal step, one frame at ``fps``)."""
        self._base, self._frames, self.dt = self.now(), 0, self.normal_dt if dt is None else float(dt)

    def song_clock(self, music: MusicPlayer | None, user_offset_ms: float) -> TourSongClock:
        """A song clock on this clock (the Services hook of live play, calibration and replays)."""
        return TourSongClock(self, user_offset_ms)


class TourSongClock:
    """Song time on the tour clock, with the player's audio offset, as the audio clock would count it."""

    def __init__(self, clock: TourClock, user_offset_ms: float) -> None:
        self.clock = clock
        self.user_offset_ms = user_offset_ms
        self._t0 = clock.now()
        self._start = 0.0
        self._stopped: float | None = 0.0

    def start(self, start_s: float = 0.0) -> None:
        self._t0, self._start, self._stopped = self.clock.now(), start_s, None

    def now(self) -> float:
        if self._stopped is not None:
            return self._stopped
        return self._start + (self.clock.now() - self._t0) - self.user_offset_ms / 1000.0

    def stop(self) -> None:
        self._stopped = self.now()


def safe_text(text: str) -> str:
    """``text`` printable on any stdout: lone surrogates and the like as backslash escapes."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


@dataclass
class TourRecord:
    """What the tour saw: frames checked, PNGs written, screens visited, each leg's outcome."""

    out: Path
    size: tuple[int, int]
    every: int = 0
    frames: int = 0
    bad_frames: list[dict[str, Any]] = field(default_factory=list)
    pngs: list[str] = field(default_factory=list)
    visits: list[str] = field(default_factory=list)  # the top screen's class, each time it changed
    legs: list[dict[str, Any]] = field(default_factory=list)
    notes: dict[str, Any] = field(default_factory=dict)  # what the scripts measured on the way
    _last_top: object = None

    def frame(self, app: App, leg: str) -> None:
        """Check the frame just drawn (before the swap); write its PNG on a new visit or on the grid."""
        import numpy as np

        rgb = app.window.read_rgb()
        top = app.top
        name = type(top).__name__
        problems = [f"GL error 0x{code:04x}" for code in app.window.ctx.errors()]
        w, h = self.size
        if rgb.shape != (h, w, 3):
            problems.append(f"frame of shape {rgb.shape}, not {(h, w, 3)}")
        elif rgb.dtype.kind == "f" and not np.isfinite(rgb).all():
            problems.append("frame not finite")
        elif (rgb == rgb[0, 0]).all():
            problems.append(f"frame is one flat colour {tuple(int(c) for c in rgb[0, 0])}")
        if problems:
            self.bad_frames.append({"frame": self.frames, "leg": leg, "screen": name, "problems": problems})
        if top is not self._last_top:
            self._last_top = top
            self.visits.append(name)
            self.snap(rgb, f"{leg}-{name}")
        elif self.every and self.frames % self.every == 0:
            self.snap(rgb, f"{leg}-{name}")
        self.frames += 1

    def snap(self, rgb: Any, label: str) -> None:
        from game.atomic import write_png_atomic

        name = f"{len(self.pngs):04d}-{label}.png"
        write_png_atomic(self.out / name, rgb)
        self.pngs.append(name)

    @property
    def ok(self) -> bool:
        return not self.bad_frames and all(leg["error"] is None for leg in self.legs)


def _error(exc: BaseException, app: App | None) -> dict[str, Any]:
    """A leg's failure for the report: crash or lost way, the screen on top, the traceback's last lines."""
    message = " ".join(safe_text(str(exc)).split())[:2000]  # one line (a GLError's repr spans many)
    frames = traceback.extract_tb(exc.__traceback__)
    root = str(Path(__file__).resolve().parent.parent)  # the project's own frames, not the libraries' under it
    own = [f for f in frames if f.filename.startswith(root) and "site-packages" not in f.filename]
    frames = (own or frames)[-TRACEBACK_LINES:]
    lines = [f"{frame.filename}:{frame.lineno} in {frame.name}: {frame.line}" for frame in frames]
    return {"kind": "lost" if isinstance(exc, TourError) else "crash", "type": type(exc).__name__,
            "message": message, "screen": type(app.top).__name__ if app and app.top else None,
            "traceback": [safe_text(line) for line in lines] + [f"{type(exc).__name__}: {message[:300]}"]}


def run_leg(window: Window, services: Services, clock: TourClock, name: str,
            script: Callable[[Any], Iterator[None]], record: TourRecord, stages: Any) -> dict[str, Any]:
    """One leg: a fresh App at the title screen, driven by ``script`` until the stack empties."""
    import pygame

    from game.app import App
    from game.screens.title import TitleScreen
    from game.tour_script import Driver

    pygame.event.clear()
    frames_before, leg = record.frames, {"name": name, "frames": 0, "screens": [], "error": None}
    started = time.perf_counter()
    app: App | None = None
    steps: Iterator[None] | None = None
    try:
        app = App(window=window, clock=clock, services=services, step=clock.step)
        driver = Driver(app, clock, record, name)
        steps = script(driver)

        def hook(app_: App, index: int) -> None:
            record.frame(app_, name)
            try:
                next(steps)
            except StopIteration:
                app_.quit()

        app.frame_hook = hook
        app.push(TitleScreen(stages))
        app.run(max_frames=LEG_FRAME_LIMIT)
        if app.stack:
            raise TourError(f"leg {name} did not end within {LEG_FRAME_LIMIT} frames (at {type(app.top).__name__})")
    except Exception as exc:  # noqa: BLE001 - the crash is what the tour reports; the next leg still runs
        leg["error"] = _error(exc, app)
    finally:
        if steps is not None:
            steps.close()
        if app is not None:
            _unwind(app, leg)
            leg["screens"] = list(app.log)
        window.ctx.reset_state()
        window.ctx.errors()
    leg["frames"] = record.frames - frames_before
    leg["wall_s"] = round(time.perf_counter() - started, 2)
    record.legs.append(leg)
    return leg


def _unwind(app: App, leg: dict[str, Any]) -> None:
    """Leave every screen still stacked (a crashed leg) and release the app's GL objects."""
    while app.stack:
        screen = app.stack.pop()
        try:
            screen.on_exit()
        except Exception as exc:  # noqa: BLE001 - reported with the leg; the others must still be released
            leg["error"] = leg["error"] or _error(exc, app)
    app.release()


def run_tour(args: argparse.Namespace) -> tuple[TourRecord, dict[str, Any]]:
    """The whole tour; returns the record and the report written to ``<out>/tour.json``."""
    from game.audio.music import MusicPlayer
    from game.commands import load_services, stage_choice
    from game.render.window import Window
    from game.services import UserDirs
    from game.tour_script import LEGS

    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    user = args.user_dir or out / "user"
    record = TourRecord(out=out, size=args.size, every=max(0, args.every))
    report: dict[str, Any] = {"songs_dirs": [safe_text(str(d)) for d in args.songs_dir], "size": list(args.size),
                              "user_dir": safe_text(str(user))}
    started = time.perf_counter()
    services = window = None
    leaks: list[str] = []
    try:
        services = load_services(args, UserDirs(config=user / "config", data=user / "data"))
        clock = TourClock(args.fps)
        services.song_clocks = clock.song_clock
        report.update(songs=len(services.songs), broken=len(services.broken))
        window = Window.create(size=args.size, title="Cam2Dance tour", headless=True, vsync=False)
        services.music = MusicPlayer.open()
        stages = stage_choice(args, services)
        for name, script in LEGS:
            run_leg(window, services, clock, name, lambda d, s=script: s(d, args), record, stages)
    except Exception as exc:  # noqa: BLE001 - set-up failed before (or between) the legs: one crash, reported
        record.legs.append({"name": "set-up", "frames": 0, "screens": [], "error": _error(exc, None)})
    finally:
        if services is not None and services.music is not None:
            services.music.close()
        if window is not None:
            leaks = window.close()
    reached = sorted({name for leg in record.legs for name in leg["screens"]})
    report.update(ok=record.ok, screens_reached=reached, screens_visited=record.visits, frames=record.frames,
                  all_frames_ok=not record.bad_frames, bad_frames=record.bad_frames[:50], legs=record.legs,
                  pngs=record.pngs, notes=record.notes, gl_leaks=leaks,
                  messages=[safe_text(m)[:500] for m in (services.messages if services else [])],
                  wall_s=round(time.perf_counter() - started, 2))
    from game.atomic import write_text_atomic

    write_text_atomic(out / "tour.json", json.dumps(report, indent=1) + "\n")
    return record, report


def cmd_tour(args: argparse.Namespace) -> int:
    """Run the tour; print one line per leg and the outcome. Exit 0 only when nothing crashed."""
    os.environ["SDL_AUDIODRIVER"] = "dummy"  # the tour is never heard
    try:  # before anything runs: a report that cannot be written must not be found out at the end
        args.out.mkdir(parents=True, exist_ok=True)
        probe = args.out / f".tour-{os.getpid()}.tmp"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        print(f"tour: --out {safe_text(str(args.out))}: cannot write there ({exc.strerror or exc})")
        return 2
    record, report = run_tour(args)
    for leg in record.legs:
        error = leg["error"]
        state = "ok" if error is None else f"{error['kind'].upper()} at {error['screen']}: {error['type']}: " \
                                          f"{error['message'][:300]}"
        print(f"tour: leg {leg['name']}: {leg['frames']} frames in {leg.get('wall_s', 0):.1f} s, "
              f"{' > '.join(leg['screens'])}: {state}")
        if error is not None and error["kind"] == "crash":
            print("\n".join(f"    {line}" for line in error["traceback"]))
    for bad in record.bad_frames[:5]:
        print(f"tour: bad frame {bad['frame']} ({bad['leg']}, {bad['screen']}): {', '.join(bad['problems'])}")
    if report.get("gl_leaks"):
        print(f"tour: {len(report['gl_leaks'])} GL objects still alive at close")
    print(f"tour: {len(report['screens_reached'])} screens reached ({', '.join(report['screens_reached'])}), "
          f"{record.frames} frames, {len(record.bad_frames)} bad, {len(record.pngs)} PNGs, "
          f"{report['wall_s']:.1f} s; report {args.out / 'tour.json'}")
    return 0 if record.ok else 1


def _number(lo: float, hi: float, integer: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite number in [lo, hi] (game.numeric's rule), a whole one where asked."""
    from game.numeric import NumberError, parse_finite

    def parse(text: str) -> float:
        try:
            value = parse_finite(text, lo, hi)
        except NumberError as exc:
            raise argparse.ArgumentTypeError(f"{text[:40]!r} {exc}") from None
        if integer and not value.is_integer():
            raise argparse.ArgumentTypeError(f"{text!r} must be a whole number")
        return int(value) if integer else value

    return parse


def add_tour_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``tour`` sub-command; its handler is ``cmd_tour`` (see game.cli.HANDLERS)."""
    from game.cli import _size

    p = subparsers.add_parser("tour", help="walk through every screen headless; PNGs and a JSON report",
                              allow_abbrev=False)
    p.add_argument("--songs-dir", action="append", type=Path, default=[],
                   help="a StepMania Songs/ folder (repeatable); the bundled songs are always included")
    p.add_argument("--out", type=Path, required=True, help="folder for the PNGs and tour.json")
    p.add_argument("--size", type=_size, default=DEFAULT_SIZE, help="frame size WxH (default 640x360)")
    p.add_argument("--user-dir", type=Path, default=None,
                   help="the settings and scores the tour uses: <dir>/config, <dir>/data (default <out>/user)")
    p.add_argument("--fps", type=_number(1.0, 240.0), default=30.0, help="frames per second of the manual clock")
    p.add_argument("--every", type=_number(0, 10**6, integer=True), default=0,
                   help="also write every N-th frame (0: one PNG per visit)")
    p.add_argument("--play-s", type=_number(0.0, 600.0), default=3.0,
                   help="seconds of each scripted play before it moves on")
    p.add_argument("--stages-dir", action="append", type=Path, default=[],
                   help="a folder of stage .toml files (repeatable); the bundled stages are always included")
    return p
