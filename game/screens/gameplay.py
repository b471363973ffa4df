"""Gameplay: runs one play (``game.plays.Play``) and draws the stage, then the arrow track.

The screen never measures time itself: once a frame its play reads the song clock (the audio clock in
play, a frame-counting clock in headless demos), judges every event at its own timestamp (so the frame
rate cannot change a judgment) and hands the frame's ``PlaySnapshot`` to the track, the HUD and the dancer.
Key presses are stamped by the play's one rule. The screen owns the stage's renderer and the dancer from
``on_enter`` to ``on_exit``; a stage that cannot be drawn leaves the plain background. A live play whose
stage is too slow for the machine falls back to the simple stage.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import pygame

from game.chart.scroll import read_bpm
from game.config import speed_mods
from game.plays import Play
from game.screens import ui
from game.screens.base import Frame
from game.screens.song_hud import SongHud
from game.screens.stage_choice import FALLBACK_NOTE, first_line, open_stage
from game.screens.track_view import TrackView
from game.sdl.pad_events import CONTROL

if TYPE_CHECKING:
    from game.app import App
    from game.play import PlaySession
    from game.plays import PlaySetup
    from game.render.dancer_view import DancerView
    from game.render.stage_renderer import StageRenderer

FALLBACK_STAGE = "simple"  # the fastest stage, for machines too slow for the chosen one
QUIT_HOLD_S = 1.0  # Escape (or a pad's back) held this long leaves the song, no score kept
GIVE_UP_HOLD_S = 1.5  # Enter (or a pad's start) held this long gives the song up: failed, to the results
SLOW_FRAME_S = 1.0 / 20.0  # a live frame slower than this (median) is too slow to dance to
SLOW_FRAME_SAMPLE = 30  # frames measured before deciding


class GameplayScreen:
    """One chart for one or two players; calls ``on_finish(reports)`` when the song is over."""

    def __init__(self, setup: PlaySetup, on_finish: Callable[[list[dict]], None] | None = None) -> None:
        self.setup = setup
        self.on_finish = on_finish
        self.play = Play(setup)
        self.view = TrackView(setup.charts, speed_mods(setup.settings), read_bpm(setup.song.bpm_range[1]),
                              setup.settings.timing_indicator, self.play.session.windows)
        self.hud = SongHud(setup.song, setup.charts)
        self.now = 0.0  # the app's UI time at the last update (held buttons are timed on it)
        self.holding: dict[str, float] = {}  # "quit" / "give_up" -> UI time the hold began
        self.app: App | None = None
        self.done = False
        self.stage: StageRenderer | None = None
        self.stage_info: dict | None = None  # {"name", "effect", "passes"} of the last frame's stage
        self.dancer: DancerView | None = None
        self.frame_times: list[float] = []

    @property
    def session(self) -> PlaySession:
        return self.play.session

    @property
    def t(self) -> float:
        """The song time of the current frame (read once a frame by the play)."""
        return self.play.t

    @property
    def start_s(self) -> float:
        return self.play.start_s

    @property
    def end_s(self) -> float:
        return self.play.end_s

    def on_enter(self, app: App) -> None:
        self.app = app
        if self.setup.stage:
            self._open_stage(self.setup.stage)
        self.play.start()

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
            from game.dancer.layout import placement_of
            from game.dancer.motion import DancerMotion
            from game.render.dancer_view import DancerView

            try:
                self.dancer = DancerView(app.window.ctx, DancerMotion.from_chart(self.setup.charts[0]),
                                         placement_of(self.stage.descriptor.dancer))
            except Exception as exc:  # noqa: BLE001 - the song plays on without its dancer
                app.notify(f"{self.setup.song.simfile_path}: no dancer for this chart: {first_line(exc)}")

    def on_exit(self) -> None:
        self.play.stop()
        self._drop_stage()

    def _drop_stage(self) -> None:
        if self.dancer is not None:
            self.dancer.release()
            self.dancer = None
        if self.stage is not None:
            self.stage.release()
            self.stage = None

    takes_controls = True  # pad input comes as ControlEvents (a pad's panels are not menu keys here)

    def handle(self, event: object) -> None:
        kind = getattr(event, "type", None)
        if kind == CONTROL:
            menu = self._menu_button(event.control)
            if menu is not None:
                self._hold(menu, event.pressed)
            elif self.setup.keyboard is not None:
                self.setup.keyboard.feed(event.control, event.pressed, self.play.input_time(event))
            return
        if kind not in (pygame.KEYDOWN, pygame.KEYUP):
            return
        down = kind == pygame.KEYDOWN
        if event.key == pygame.K_ESCAPE:
            self._hold("quit", down)
        elif event.key in (pygame.K_RETURN, pygame.K_KP_ENTER):
            self._hold("give_up", down)
        elif self.setup.keyboard is not None:
            self.setup.keyboard.feed(event.key, down, self.play.input_time(event))

    def _menu_button(self, control: str) -> str | None:
        """"quit" for a pad's back button, "give_up" for its start, None for the rest."""
        if self.app is None:
            return None
        button = self.app.services.bindings().menu.get(control)
        return None if button is None else {"back": "quit", "start": "give_up"}[button[1]]

    def _hold(self, what: str, down: bool) -> None:
        if down:
            self.holding.setdefault(what, self.now)
        else:
            self.holding.pop(what, None)

    def hold_progress(self) -> tuple[str, float]:
        """The hold under way ("quit" or "give_up", "" for none) and how far it has got, 0..1 (for the HUD)."""
        held = {what: (self.now - since) / (QUIT_HOLD_S if what == "quit" else GIVE_UP_HOLD_S)
                for what, since in self.holding.items()}
        if not held:
            return "", 0.0
        what = max(held, key=held.get)
        return what, max(0.0, held[what])

    def leave(self) -> None:
        """Leave the song now, keeping no score (Escape held)."""
        self.done = True
        self.play.stop()
        if self.app is not None:
            self.app.pop()

    def give_up(self) -> None:
        """Give the song up (Enter held): every player fails, and the results are shown."""
        self.play.session.give_up()
        self.finish()

    def update(self, now: float) -> None:
        """One frame of the play; ``now`` (the app's UI time) is not song time: the play reads its clock."""
        self.now = now
        if self.done:
            return
        if "quit" in self.holding and now - self.holding["quit"] >= QUIT_HOLD_S:
            self.leave()
            return
        if "give_up" in self.holding and now - self.holding["give_up"] >= GIVE_UP_HOLD_S:
            self.give_up()
            return
        self.play.tick()
        if self.play.over:
            self.finish()

    def finish(self) -> None:
        """Stop the song and hand the reports on."""
        self.done = True
        self.play.stop()
        reports = self.play.reports()
        if self.on_finish is not None:
            self.on_finish(reports)

    def draw(self, frame: Frame) -> None:
        """The stage first (song time moves its camera), then the track and HUD over it: all from the
        frame's snapshot."""
        shown_t = self.t - self.setup.settings.visual_delay_ms / 1000.0
        if not self._draw_stage(frame, shown_t):
            ui.clear(frame, ui.BACKGROUND)
        layouts = self.view.draw(frame, self.play.snapshot, shown_t)
        with frame.batch.batched():
            self.hud.draw(frame, self.play.snapshot, self.t, self.progress(), layouts, *self.hold_progress())

    def _draw_stage(self, frame: Frame, t: float) -> bool:
        """Render the stage straight into the window's framebuffer; False when there is none (any more)."""
        if self.stage is None:
            return False
        frame.ctx.screen.use()
        extra = self._dancer_items(t)
        try:
            passes = self.stage.render(t, (frame.width, frame.height), extra, players=len(self.setup.charts))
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
            return tuple(self.dancer.items(t, self.play.snapshot.pressed))
        except Exception as exc:  # noqa: BLE001 - the song and its stage play on without the dancer
            self.dancer.release()
            self.dancer = None
            if self.app is not None:
                self.app.notify(f"{self.setup.song.simfile_path}: the dancer failed: {first_line(exc)}; "
                                f"the stage plays on without it")
            return ()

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
            self.hud.stage_note = f"{FALLBACK_STAGE} stage: {name!r} drew at {1 / median:.0f} fps here"
            self._open_stage(FALLBACK_STAGE)

    def progress(self) -> float:
        """How far through the song we are, 0..1."""
        return self.play.progress()
