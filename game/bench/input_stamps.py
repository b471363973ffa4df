"""Bench section ``input``: how far a press's judged time is from when it was made, at every frame rate.

A thread of its own (a stand-in for a device: it shares nothing with the render loop) presses the panels
of a real chart at known instants, posting key events (the keyboard path) or joystick button events of a
virtual pad (the pad path) into SDL's queue, while the real game loop plays the chart live, drawing its
stage, held at 10, 30, 60 and 144 frames a second. Each press is judged at the time the game stamped it;
the error is that time minus the true one. The same presses, at their true times, are then replayed at 240
frames a second, and the two plays' judgments are compared note by note.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from game.chart.song import Chart, Song
    from game.input.events import PanelEvent
    from game.render.window import Window

FRAME_RATES = (10, 30, 60, 144)
REPLAY_FPS = 240
PAD_INSTANCE = 4242  # the virtual pad's SDL instance id
HOLD_S = 0.05  # each press is let go this long after it
EDGE_MARGIN_S = 0.010  # presses are placed at least this far from every window's edge


class VirtualPad:
    """A joystick as ``game.input.pads.PadRegistry`` opens one, with no device behind it."""

    def __init__(self, instance_id: int = PAD_INSTANCE, name: str = "Cam2Dance virtual pad") -> None:
        self.instance_id, self.name = instance_id, name

    def get_instance_id(self) -> int:
        return self.instance_id

    def get_name(self) -> str:
        return self.name

    def quit(self) -> None:
        pass


@dataclass(frozen=True)
class Press:
    """One planned press: panel, song time it is aimed at."""

    panel: int
    song_t: float


def plan_presses(chart: Chart, windows: object, start_s: float, end_s: float, seed: int = 7) -> list[Press]:
    """A press for each tap between ``start_s`` and ``end_s``, off the beat by a random amount that keeps it
    ``EDGE_MARGIN_S`` from every window edge (so a judgment cannot hinge on a stamp within the margin)."""
    from game.chart.notes import NoteKind

    rng = np.random.default_rng(seed)
    edges = np.array([windows.w1, windows.w2, windows.w3, windows.w4])
    notes = chart.notes
    presses: list[Press] = []
    last_on: dict[int, float] = {}
    for t, panel, kind in zip(notes.time, notes.panel, notes.kind, strict=True):
        if not (start_s <= t <= end_s) or kind != NoteKind.TAP:
            continue
        offset = float(rng.uniform(-0.08, 0.08))
        if np.min(np.abs(np.abs(offset) - edges)) < EDGE_MARGIN_S:
            offset = float(np.sign(offset) * (windows.w1 / 2))
        when = float(t) + offset
        if when - last_on.get(int(panel), -np.inf) < HOLD_S + 0.03:  # too close to the last press on the panel
            continue
        last_on[int(panel)] = when
        presses.append(Press(int(panel), when))
    return sorted(presses, key=lambda p: p.song_t)


class PressSource(threading.Thread):
    """Posts the planned presses into SDL's queue at their instants; ``true`` keeps when each was posted."""

    def __init__(self, presses: list[Press], to_perf: object, source: str, post: object) -> None:
        super().__init__(name="bench-presses", daemon=True)
        self.presses, self.to_perf, self.source, self.post = presses, to_perf, source, post
        self.true: list[tuple[int, bool, float]] = []  # (panel, pressed, perf_counter when posted)
        self.stopped = threading.Event()

    def run(self) -> None:
        import pygame

        from game.threads import raise_priority

        raise_priority()  # a device's own thread: the OS does not keep it waiting behind the render loop
        keys = (pygame.K_LEFT, pygame.K_DOWN, pygame.K_UP, pygame.K_RIGHT)
        actions = sorted([(p.song_t, p.panel, True) for p in self.presses]
                         + [(p.song_t + HOLD_S, p.panel, False) for p in self.presses])
        for song_t, panel, pressed in actions:
            target = self.to_perf(song_t)
            while (left := target - time.perf_counter()) > 0:
                if self.stopped.wait(min(left, 0.002) if left > 0.0015 else 0):
                    return
            now = time.perf_counter()
            if self.source == "keyboard":
                kind = pygame.KEYDOWN if pressed else pygame.KEYUP
                event = pygame.event.Event(kind, key=keys[panel], mod=0, unicode="", scancode=0)
            else:
                kind = pygame.JOYBUTTONDOWN if pressed else pygame.JOYBUTTONUP
                event = pygame.event.Event(kind, instance_id=PAD_INSTANCE, joy=0, button=panel)
            self.post(event)  # through the app's pump: pygame's event calls never overlap
            self.true.append((panel, pressed, now))


def bench_settings(source: str) -> object:
    """Settings binding the virtual pad's buttons 0..3 to player 1's panels (next to the arrow keys)."""
    from game.config import Settings

    settings = Settings()
    if source == "pad":
        settings.bindings = {"p1": {name: [key, f"joy0:button{i}"] for i, (name, key) in
                                    enumerate((("left", "left"), ("down", "down"), ("up", "up"),
                                               ("right", "right")))}}
    return settings


def live_run(window: Window, song: Song, chart: Chart, source: str, fps: float, seconds: float,
             stage: str | None = "simple") -> dict:
    """Play ``chart`` live to ``seconds`` past its first note at ``fps`` with presses from a thread: the record,
    plus the judged presses and the true ones (for the replay)."""
    import tempfile
    from pathlib import Path

    from game.app import App
    from game.clock import WallClock
    from game.input.pads import PadRegistry
    from game.plays import live_play
    from game.screens.gameplay import GameplayScreen
    from game.services import Services, UserDirs

    with tempfile.TemporaryDirectory() as tmp:
        services = Services(settings=bench_settings(source), dirs=UserDirs(Path(tmp) / "c", Path(tmp) / "d"),
                            pads=PadRegistry(open_pad=lambda index: (VirtualPad(), {})))
        if source == "pad":
            services.pads.connect(0)
        app = App(window=window, clock=WallClock(), services=services, live=True, max_fps=fps)
        setup = live_play(app, song, [chart], stage, None)
        screen = GameplayScreen(setup, lambda reports: None)
        clock = setup.clock
        frames: list[float] = []

        first = float(chart.notes.time[0])
        end_s = first + seconds

        def hook(app_: App, index: int) -> None:
            frames.append(time.perf_counter())
            if screen.t >= end_s and not screen.done:
                screen.finish()
                app_.pop()

        app.frame_hook = hook
        app.push(screen)
        presses = plan_presses(chart, screen.session.windows, first, end_s - 0.3)
        # Song time runs on perf_counter from the clock's start: map it once the play has started.
        t0_perf, t0_song = time.perf_counter(), clock.now()
        presser = PressSource(presses, lambda s: t0_perf + (s - t0_song), source, app.pump.post)
        presser.start()
        try:
            app.run()
        finally:
            presser.stopped.set()
            presser.join()
            app.release()
        judged = [e for e in setup.events if e.player == 0]
        # the silent song clock runs on perf_counter at rate 1: the same map the presses were aimed by
        true_events = [(panel, pressed, t0_song + (perf - t0_perf)) for panel, pressed, perf in presser.true]
        report = screen.session.report(0)
        judgments = screen.play.snapshot.players[0].judgment.copy()
    steps = np.diff(frames)
    errors = _errors(judged, true_events)
    return {"source": source, "fps": fps, "presses": int(sum(1 for _, p, _ in true_events if p)),
            "thread_priority": app.pump.priority,
            "achieved_fps": float(1.0 / np.median(steps)) if len(steps) else 0.0,
            "mean_ms": float(np.mean(errors)) if errors.size else None,
            "p99_ms": float(np.percentile(np.abs(errors), 99)) if errors.size else None,
            "max_ms": float(np.max(np.abs(errors))) if errors.size else None,
            "_true": true_events, "_judgments": judgments, "_report": report, "_start_s": screen.start_s,
            "_end_s": end_s}


def _errors(judged: list[PanelEvent], true_events: list[tuple[int, bool, float]]) -> np.ndarray:
    """Judged time minus true time for each press, matched in order per panel (ms)."""
    out = []
    for panel in range(4):
        got = [e.t for e in judged if e.panel == panel and e.pressed]
        want = [t for p, pressed, t in true_events if p == panel and pressed]
        if len(got) != len(want):
            raise RuntimeError(f"panel {panel}: {len(want)} presses made, {len(got)} judged")
        out += [(g - w) * 1000.0 for g, w in zip(got, want, strict=True)]
    return np.asarray(out)


def replay_judgments(song: Song, chart: Chart, true_events: list[tuple[int, bool, float]], start_s: float,
                     end_s: float, fps: float = REPLAY_FPS) -> tuple[np.ndarray, dict]:
    """The same presses at their true times, judged by a play ticked at ``fps`` over the same span."""
    from game.clock import FrameSongClock, ManualClock
    from game.config import Settings
    from game.input.events import PanelEvent
    from game.input.replay import ReplaySource
    from game.plays import Play, build_play

    manual = ManualClock(fps)
    events = [PanelEvent(0, panel, pressed, t) for panel, pressed, t in true_events]
    setup = build_play(song, chart, Settings(), FrameSongClock(manual), [ReplaySource(events)])
    play = Play(setup)
    setup.clock.start(start_s)
    while play.t < end_s:
        play.tick()
        manual.step()
    return play.snapshot.players[0].judgment.copy(), play.session.report(0)


def input_section(window: Window, frame_rates: tuple[int, ...] = FRAME_RATES, seconds: float = 30.0,
                  song_name: str = "Neon Arcade", difficulty: str = "Hard") -> dict:
    """The section's records (``"input"``) and the live-versus-replay check at the lowest frame rate."""
    from game.chart.library import scan_songs
    from game.paths import BUNDLED_SONGS

    songs, _ = scan_songs([BUNDLED_SONGS])
    song = next(s for s in songs if s.title == song_name)
    chart = next((c for c in song.charts if c.difficulty == difficulty), song.charts[-1])
    records, check = [], None
    for source in ("keyboard", "pad"):
        for fps in frame_rates:
            run = live_run(window, song, chart, source, fps, seconds)
            if check is None:
                replayed, report = replay_judgments(song, chart, run["_true"], run["_start_s"], run["_end_s"])
                settled = chart.notes.time < run["_end_s"] - 0.6  # judged (or missed) in both plays
                live = run["_judgments"]
                check = {"source": source, "live_fps": fps, "replay_fps": REPLAY_FPS,
                         "notes": int(settled.sum()), "judged": int((live[settled] != 0).sum()),
                         "same_judgments": bool(np.array_equal(replayed[settled], live[settled])),
                         "differing_notes": np.flatnonzero(replayed[settled] != live[settled]).tolist(),
                         "live_counts": run["_report"]["judgments"], "replay_counts": report["judgments"]}
            records.append({k: v for k, v in run.items() if not k.startswith("_")})
    return {"records": records, "live_vs_replay": check}
