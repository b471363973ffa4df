"""Gameplay: feeds timestamped input to the play session and draws the stage, then the arrow track.

The screen never measures time itself: it asks its song clock (the audio clock in
play, a frame-counting clock in headless demos) and judges every event at its own
timestamp, so the frame rate cannot change a judgment. The screen owns the stage's
renderer and the dancer from ``on_enter`` to ``on_exit``; a stage that cannot be drawn leaves the plain
background. A live play whose stage is too slow for the machine falls back to the simple stage.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import pygame

from game.play import PlaySession, TimingWindows
from game.screens import ui
from game.screens.base import Frame
from game.screens.stage_choice import FALLBACK_NOTE, first_line, open_stage, stage_dirs
from game.screens.track_view import TrackView

if TYPE_CHECKING:
    from game.app import App
    from game.audio.clock import ManualClock
    from game.chart.song import Chart, Song
    from game.config import Settings
    from game.dancer.figure import DancerView
    from game.input.events import InputSource, PanelEvent
    from game.input.replay import ReplayRecorder
    from game.render.stage_renderer import StageRenderer

LEAD_IN_S = 1.5  # time before the first note, at least
TAIL_S = 1.0  # time after the last judgment deadline before results


FALLBACK_STAGE = "simple"  # the fastest stage, for machines too slow for the chosen one
SLOW_FRAME_S = 1.0 / 20.0  # a live frame slower than this (median) is too slow to dance to
SLOW_FRAME_SAMPLE = 30  # frames measured before deciding


class KeyFeeder(Protocol):
    """Turns key presses into panel input (the keyboard source, or the keyboard's simulated feet)."""

    def feed(self, key: int, pressed: bool, t: float) -> None: ...


class StartableClock(Protocol):
    """A song clock the gameplay screen can start and stop."""

    def start(self, start_s: float = 0.0) -> None: ...

    def now(self) -> float: ...

    def stop(self) -> None: ...


class FrameSongClock:
    """Song time counted in whole frames of a manual clock: exact and deterministic."""

    def __init__(self, manual: ManualClock) -> None:
        self.manual = manual
        self._frame0 = 0
        self._start = 0.0

    def start(self, start_s: float = 0.0) -> None:
        self._frame0 = self.manual.frame
        self._start = start_s

    def now(self) -> float:
        return self._start + (self.manual.frame - self._frame0) / self.manual.fps

    def stop(self) -> None:
        pass


def windows_for(settings: Settings) -> TimingWindows:
    """The timing windows the settings ask for."""
    make = TimingWindows.itg if settings.judge_preset == "itg" else TimingWindows.stepmania
    return make(settings.judge_scale)


@dataclass
class PlaySetup:
    """Everything one play needs; built by song select (live) or the demo command (scripted)."""

    song: Song
    charts: Sequence[Chart]  # one per player
    sources: Sequence[InputSource]
    clock: StartableClock
    settings: Settings
    keyboard: KeyFeeder | None = None
    recorder: ReplayRecorder | None = None
    events: list[PanelEvent] = field(default_factory=list)  # every event judged, in order
    stage: str | None = None  # the stage drawn behind the track (None: the plain background)
    stage_dirs: Sequence[Path] = field(default_factory=stage_dirs)
    dancer: bool = True  # a dancer performs player 1's chart on the stage
    frame_timer: Callable[[], float] | None = None  # wall clock of a live play, to spot a too-slow stage


class GameplayScreen:
    """One chart for one or two players; calls ``on_finish(reports)`` when the song is over."""

    def __init__(self, setup: PlaySetup, on_finish: Callable[[list[dict]], None] | None = None) -> None:
        self.setup = setup
        self.on_finish = on_finish
        settings = setup.settings
        tracks = [c.notes for c in setup.charts]
        self.session = PlaySession(tracks, windows_for(settings), players=len(tracks),
                                   fail_enabled=settings.fail_enabled)
        self.view = TrackView(setup.charts, settings.scroll_speed)
        firsts = [float(t.time[0]) for t in tracks if len(t)]
        self.start_s = min(0.0, min(firsts, default=0.0) - LEAD_IN_S)
        ends = [j.last_deadline for j in self.session.judges if len(j.notes)]
        self.end_s = max(ends, default=0.0) + TAIL_S
        self.t = self.start_s
        self.app: App | None = None
        self.done = False
        self.stage: StageRenderer | None = None
        self.stage_info: dict | None = None  # {"name", "effect", "passes"} of the last frame's stage
        self.dancer: DancerView | None = None
        self.frame_times: list[float] = []

    def on_enter(self, app: App) -> None:
        self.app = app
        if self.setup.stage:
            self._open_stage(self.setup.stage)
        self.setup.clock.start(self.start_s)

    def _open_stage(self, name: str) -> None:
        """Open stage ``name`` (and the dancer on it); a failure is one warning and the plain background."""
        app = self.app
        from game.config import effect_overrides

        self.stage, problem = open_stage(app.window.ctx, name, self.setup.stage_dirs,
                                         effect_overrides(self.setup.settings))
        if problem is not None:
            app.notify(problem)
            return
        self.stage_info = {"name": self.stage.descriptor.name, "effect": self.stage.effect_name, "passes": []}
        if self.setup.dancer and len(self.setup.charts[0].notes):
            from game.dancer.figure import DancerView
            from game.dancer.layout import placement_of
            from game.dancer.motion import DancerMotion

            try:
                self.dancer = DancerView(app.window.ctx, DancerMotion.from_chart(self.setup.charts[0]),
                                         placement_of(self.stage.descriptor.dancer))
            except Exception as exc:  # noqa: BLE001 - the song plays on without its dancer
                app.notify(f"{self.setup.song.simfile_path}: no dancer for this chart: {first_line(exc)}")

    def on_exit(self) -> None:
        self.setup.clock.stop()
        self._drop_stage()

    def _drop_stage(self) -> None:
        if self.dancer is not None:
            self.dancer.release()
            self.dancer = None
        if self.stage is not None:
            self.stage.release()
            self.stage = None

    def handle(self, event: object) -> None:
        kind = getattr(event, "type", None)
        if kind not in (pygame.KEYDOWN, pygame.KEYUP):
            return
        if kind == pygame.KEYDOWN and event.key == pygame.K_ESCAPE:
            self.done = True
            if self.app is not None:
                self.app.pop()
            return
        if self.setup.keyboard is not None:
            self.setup.keyboard.feed(event.key, kind == pygame.KEYDOWN, self.setup.clock.now())

    def update(self, now: float) -> None:
        if self.done:
            return
        t = self.setup.clock.now()
        self.t = t
        events = sorted((e for src in self.setup.sources for e in src.poll(t)), key=lambda e: e.t)
        self.setup.events.extend(events)
        if self.setup.recorder is not None:
            self.setup.recorder.extend(events)
        self.session.feed(events)
        self.session.advance(t)
        if t >= self.end_s or all(self.session.live(p).failed for p in range(self.session.players)):
            self.finish()

    def finish(self) -> None:
        """Stop the song and hand the reports on."""
        self.done = True
        self.setup.clock.stop()
        reports = [self.session.report(p) for p in range(self.session.players)]
        if self.on_finish is not None:
            self.on_finish(reports)

    def draw(self, frame: Frame) -> None:
        """The stage first (song time moves its camera), then the track and HUD over it."""
        shown_t = self.t - self.setup.settings.visual_delay_ms / 1000.0
        if not self._draw_stage(frame, shown_t):
            ui.clear(frame, ui.BACKGROUND)
        self.view.draw(frame, self.session, shown_t, self.t, self.progress())

    def _draw_stage(self, frame: Frame, t: float) -> bool:
        """Render the stage straight into the window's framebuffer; False when there is none (any more)."""
        if self.stage is None:
            return False
        frame.ctx.screen.use()
        extra = self._dancer_items(t)
        try:
            passes = self.stage.render(t, (frame.width, frame.height), extra)
        except Exception as exc:  # noqa: BLE001 - a stage that breaks mid-song must not stop the song
            if self.app is not None:
                desc = self.stage.descriptor
                self.app.notify(f"{desc.path}: stage {desc.name!r} failed to draw: {first_line(exc)}; "
                                f"{FALLBACK_NOTE}")
            self._drop_stage()
            self.stage_info = None
            frame.ctx.reset_state()
            return False
        self.stage_info["passes"] = list(passes)
        self._watch_frame_rate()
        return True

    def _dancer_items(self, t: float) -> tuple:
        """The dancer's draw items at ``t``; a dancer that fails mid-song leaves the stage (one line), not the
        song."""
        if self.dancer is None:
            return ()
        try:
            return tuple(self.dancer.items(t, self._panels_down()))
        except Exception as exc:  # noqa: BLE001 - the song and its stage play on without the dancer
            self.dancer.release()
            self.dancer = None
            if self.app is not None:
                self.app.notify(f"{self.setup.song.simfile_path}: the dancer failed: {first_line(exc)}; "
                                f"the stage plays on without it")
            return ()

    def _panels_down(self) -> list[bool]:
        """The panels any player holds down now: they light on the stage's dance mat."""
        judges = self.session.judges
        return [any(bool(j.panels_down[p]) for j in judges) for p in range(4)]

    def _watch_frame_rate(self) -> None:
        """In live play, swap a stage the machine cannot draw fast enough for the simple one (once)."""
        timer = self.setup.frame_timer
        if timer is None or self.stage is None or self.stage.descriptor.name == FALLBACK_STAGE:
            return
        self.frame_times.append(timer())
        if len(self.frame_times) <= SLOW_FRAME_SAMPLE:
            return
        steps = sorted(b - a for a, b in zip(self.frame_times, self.frame_times[1:], strict=False))
        self.frame_times.clear()
        self.setup.frame_timer = None  # decide once per song
        median = steps[len(steps) // 2]
        if median > SLOW_FRAME_S:
            name = self.stage.descriptor.name
            self._drop_stage()
            self.app.notify(f"stage {name!r} draws at {1 / median:.0f} fps on this machine: "
                            f"switching to the {FALLBACK_STAGE!r} stage")
            self._open_stage(FALLBACK_STAGE)

    def progress(self) -> float:
        """How far through the song we are, 0..1."""
        span = max(self.end_s - self.start_s, 1e-9)
        return min(1.0, max(0.0, (self.t - self.start_s) / span))


def start_live_play(app: App, song: Song, chart: Chart, players: int, stage: str | None,
                    stage_dirs: Sequence[Path]) -> None:
    """Play ``chart`` with the keyboard and the music on ``stage`` (None: no stage), then show the results.

    A play that reaches its end is entered in the score book: each player's score that makes the chart's
    table is kept with its replay in the user's data folder.
    """
    from game.audio.music import AudioSongClock
    from game.config import key_bindings
    from game.input.tracker.select import CALIBRATION_FILE, open_feet_input
    from game.screens.replays import keep_scores, load_song_music
    from game.screens.results import ResultsScreen

    settings = app.settings
    music = load_song_music(app, song)
    clock = AudioSongClock(music, user_offset_ms=settings.audio_offset_ms)
    cameras = app.services.cameras
    feet, source, note = open_feet_input(not cameras, key_bindings(settings), clock.now,
                                         app.services.dirs.config / CALIBRATION_FILE, players,
                                         probe=lambda: cameras)
    if note:
        app.services.warn(note)
    setup = PlaySetup(song=song, charts=[chart] * players, sources=[source], clock=clock, settings=settings,
                      keyboard=feet, stage=stage, stage_dirs=stage_dirs, frame_timer=time.perf_counter)

    def show_results(reports: list[dict]) -> None:
        ranks = keep_scores(app, song, chart, reports, setup.events)
        app.replace(ResultsScreen(song.title, chart.difficulty, reports, song=song, chart=chart, ranks=ranks,
                                  stage=stage, stage_dirs=stage_dirs))

    app.push(GameplayScreen(setup, show_results))
