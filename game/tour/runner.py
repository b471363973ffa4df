"""The screen tour: a scripted walk through every screen of the game, headless (the ``tour`` command).

The real App loop runs the real screens, from the title screen, on one manual clock (UI and song time) with
dummy audio; the scripts of :mod:`game.tour.script` drive them with pygame key and text events posted into
the app's own event path, one leg at a time (each leg a fresh App from the title screen, so a crash in one
does not hide the others). Every frame is read back and checked (full size, not one flat colour, no GL
error); a PNG is written on each screen visit (and every ``--every`` frames) and ``tour.json`` tells the
screens reached, the frames, the messages shown and any crash with its traceback. Exit 0 only when no leg
crashed or lost its way and every frame was sound.
"""

from __future__ import annotations

import argparse
import json
import time
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from game.paths import PROJECT_ROOT
from game.tour.record import (
    LEG_FRAME_LIMIT,
    TRACEBACK_LINES,
    TourClock,
    TourError,
    TourRecord,
    safe_text,
)

if TYPE_CHECKING:
    from game.app import App
    from game.render.window import Window
    from game.services import Services

__all__ = ["run_leg", "run_tour"]

def _error(exc: BaseException, app: App | None) -> dict[str, Any]:
    """A leg's failure for the report: crash or lost way, the screen on top, the traceback's last lines."""
    message = " ".join(safe_text(str(exc)).split())[:2000]  # one line (a GLError's repr spans many)
    frames = traceback.extract_tb(exc.__traceback__)
    root = str(PROJECT_ROOT)  # the project's own frames, not the libraries' under it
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
    from game.tour.script import Driver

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
    from game.commands.play import load_services, stage_choice
    from game.render.window import Window
    from game.services import UserDirs
    from game.tour.script import LEGS

    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    user = args.user_dir or out / "user"
    record = TourRecord(out=out, size=args.size, every=max(0, args.every), jpeg=getattr(args, "jpeg", False))
    report: dict[str, Any] = {"songs_dirs": [safe_text(str(d)) for d in args.songs_dir], "size": list(args.size),
                              "user_dir": safe_text(str(user))}
    started = time.perf_counter()
    services = window = None
    leaks: list[str] = []
    try:
        services = load_services(args, UserDirs(config=user / "config", data=user / "data"))
        clock = TourClock(args.fps)
        services.song_clocks = clock.song_clock
        services.pads = virtual_pads()  # the pad binding is shown with a pad the tour plugs in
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
    write_text_atomic(out / "index.html", record.gallery())
    return record, report


def virtual_pads() -> Any:
    """A pad registry whose every device is the bench's virtual pad (no hardware on a tour machine)."""
    from game.bench.input_stamps import VirtualPad
    from game.input.pads import PadRegistry

    return PadRegistry(open_pad=lambda index: (VirtualPad(), {}))
