"""The one main loop: a clock, a screen stack, the window and its renderer.

Screens never loop themselves; the app takes the events (``game.sdl.pump``: each stamped as it reached
the game), hands them to the top screen, updates it with the clock's time and draws it. Headless runs use a
manual clock, so every frame's time is exact and runs are deterministic. A live app takes events on a thread
of their own (so a blocking swap leaves none waiting), pumps SDL before the swap and while it waits for its
frame cap, and turns pad input into
``ControlEvent``s: a screen that ``takes_controls`` gets them, the others get the menu keys they stand for.
The app itself answers F12 (a screenshot into the user's data folder) and F3 (the frame-time overlay) on
every screen.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import pygame

from game.input.pads import DEVICE_EVENTS, PAD_EVENTS
from game.screens.base import Frame, Screen
from game.screens.overlay import FrameStats, draw_messages, draw_overlay, save_screenshot
from game.sdl.pad_events import CONTROL, ControlEvent, menu_key_event
from game.sdl.pump import EventPump

if TYPE_CHECKING:
    from game.audio.music import MusicPlayer
    from game.clock import Clock
    from game.config import Settings
    from game.render.window import Window
    from game.scores import ScoreBook
    from game.services import Services

SCREENSHOT_KEY = pygame.K_F12
OVERLAY_KEY = pygame.K_F3


@dataclass
class App:
    """Owns the loop. ``clock`` gives UI time; ``step`` advances a manual clock once per frame.

    Each frame reads ``clock`` once and hands that UI time to the top screen's ``update``; a play keeps its
    own song clock (``game.plays.Play``), read once a frame by the play itself.
    """

    window: Window
    clock: Clock
    services: Services
    step: Callable[[], None] | None = None
    frame_hook: Callable[[App, int], None] | None = None
    stack: list[Screen] = field(default_factory=list)
    frames: int = 0
    running: bool = True
    log: list[str] = field(default_factory=list)
    timer: Callable[[], float] = time.perf_counter  # wall time, for the frame-time overlay and messages
    overlay: bool = False  # F3: the frame-time overlay is drawn
    stats: FrameStats = field(default_factory=FrameStats)
    # (message, wall time) shown over the screen; None: not drawn yet, its time starts at the next frame
    notes: list[tuple[str, float | None]] = field(default_factory=list)
    screenshots: list[Path] = field(default_factory=list)  # every screenshot taken this run
    live: bool = False  # real time: events taken on a thread, pads read, ``max_fps`` kept
    max_fps: float | None = None  # a live frame cap (None: as fast as the swap allows)
    pump: EventPump = field(default_factory=EventPump)
    _shot_wanted: bool = field(default=False, init=False)
    _scores: ScoreBook | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        from game.render.batch2d import Batch2D
        from game.render.text import TextRenderer

        ctx = self.window.ctx
        w, h = self.window.size
        batch = Batch2D(ctx)
        from game.paths import UI_FONT

        text = TextRenderer(ctx, batch=batch, font_path=UI_FONT)
        self.frame = Frame(ctx=ctx, batch=batch, text=text, width=w, height=h)

    @property
    def settings(self) -> Settings:
        return self.services.settings

    @property
    def music(self) -> MusicPlayer | None:
        return self.services.music

    @property
    def scores(self) -> ScoreBook:
        """The player's high scores, read on first use; problems reading them are warnings."""
        if self._scores is None:
            from game.scores import ScoreBook

            self._scores = ScoreBook.load(self.services.dirs)
            self.take_warnings(self._scores.warnings)
        return self._scores

    def take_warnings(self, warnings: list[str]) -> None:
        """Pass the lines in ``warnings`` on to the player (on screen and in the log) and empty the list."""
        for line in warnings:
            self.notify(line)
        warnings.clear()

    def notify(self, message: str) -> None:
        """One line for the player: printed, kept with the run's messages and shown over the screen a while."""
        self.services.warn(message)
        self.notes.append((message, self.timer()))
        del self.notes[:-4]

    def show_notes(self, messages: list[str]) -> None:
        """Show lines already printed (the start-up warnings: a settings file kept aside, a missing folder) over
        the first frames, each for the usual time from the frame it first appears on."""
        self.notes.extend((message, None) for message in messages)

    @property
    def top(self) -> Screen | None:
        return self.stack[-1] if self.stack else None

    def push(self, screen: Screen) -> None:
        """Put ``screen`` on top and enter it."""
        self.stack.append(screen)
        self.log.append(type(screen).__name__)
        screen.on_enter(self)

    def pop(self) -> None:
        """Leave the top screen; an empty stack ends the loop."""
        if self.stack:
            self.stack.pop().on_exit()
        if not self.stack:
            self.running = False

    def replace(self, screen: Screen) -> None:
        """Swap the top screen for ``screen``."""
        if self.stack:
            self.stack.pop().on_exit()
        self.push(screen)

    def quit(self) -> None:
        self.running = False

    def run(self, max_frames: int | None = None) -> int:
        """Run until the stack empties, the window closes or ``max_frames`` pass; returns frames drawn."""
        if self.live:
            pygame.joystick.init()  # pads connected now arrive as JOYDEVICEADDED events
            self.services.pads.on_control = self._kernel_control
            self.pump.start_thread()
        try:
            self._loop(max_frames)
        finally:
            self.pump.stop_thread()
        while self.stack:
            self.stack.pop().on_exit()
        return self.frames

    def _loop(self, max_frames: int | None) -> None:
        next_frame = self.pump.timer()
        while self.running and self.stack and (max_frames is None or self.frames < max_frames):
            self.services.poll_songs()  # songs a background scan found since the last frame
            now = self.clock.now()
            for event in self.pump.take():
                self._dispatch(event)
            top = self.top
            if top is None or not self.running:
                break
            top.update(now)
            if self.top is top:
                self.window.ctx.begin_frame()
                top.draw(self.frame)
                self._draw_over(top)
                if self.frame_hook is not None:
                    self.frame_hook(self, self.frames)
                self.pump.pump()  # what came while drawing is stamped now, not after the swap
                self.window.swap()
                self.frames += 1
            if self.step is not None:
                self.step()
            if self.live and self.max_fps:
                next_frame = max(next_frame + 1.0 / self.max_fps, self.pump.timer())  # late: no catching up
                self.pump.wait_until(next_frame)

    def _dispatch(self, event: pygame.event.Event) -> None:
        """One event: the app's own keys, pads coming and going, pad input as controls; the rest to the top."""
        kind = event.type
        if kind == pygame.QUIT:
            self.running = False
        elif kind == pygame.KEYDOWN and event.key == SCREENSHOT_KEY:
            self._shot_wanted = True
        elif kind == pygame.KEYDOWN and event.key == OVERLAY_KEY:
            self.overlay = not self.overlay
        elif kind in DEVICE_EVENTS:
            self._device(event)
        elif kind == CONTROL:
            self._control(event)
        elif kind in PAD_EVENTS:
            stamp = getattr(event, "stamp", None)
            for control, pressed in self.services.pads.changes(event):
                self._control(ControlEvent(control, pressed, stamp))
        elif self.top is not None:
            self.top.handle(event)

    def _device(self, event: pygame.event.Event) -> None:
        """A pad plugged in or pulled out mid-game: say so; a pulled pad's held controls are let go."""
        pads = self.services.pads
        if event.type == pygame.JOYDEVICEADDED:
            self.notify(pads.connect(event.device_index))
            return
        line, held = pads.disconnect(event.instance_id)
        if line is not None:
            self.notify(line)
        for control in held:
            self._control(ControlEvent(control, False, getattr(event, "stamp", None)))

    def _kernel_control(self, control: str, pressed: bool, stamp: float) -> None:
        """A pad change read from the kernel on a pad's own thread: queued, stamped, for the next frame."""
        self.pump.inject(ControlEvent(control, pressed, stamp))

    def _control(self, event: ControlEvent) -> None:
        """A pad control's change: to a screen that takes controls, else as the menu key it stands for."""
        top = self.top
        if top is None:
            return
        if getattr(top, "takes_controls", False):
            top.handle(event)
        elif (key_event := menu_key_event(self.services.bindings(), event)) is not None:
            top.handle(key_event)

    def _draw_over(self, top: Screen) -> None:
        """The overlay and messages over the screen's frame, then the screenshot of it all, if asked for."""
        wall = self.timer()
        self.stats.tick(wall)
        if self.overlay:
            info = getattr(top, "stage_info", None)
            draw_overlay(self.frame, self.stats.refresh(wall, info["passes"] if info else None))
        if self.notes:
            self.notes = [(text, wall if at is None else at) for text, at in self.notes]
            draw_messages(self.frame, self.notes, wall)
        if self._shot_wanted:
            self._shot_wanted = False
            self.screenshot()

    def screenshot(self) -> Path | None:
        """Save the frame drawn so far as a PNG under ``<data dir>/screenshots/``; say where (or why not)."""
        folder = self.services.dirs.data / "screenshots"
        try:
            path = save_screenshot(self.window.read_rgb(), folder)
        except OSError as exc:
            self.notify(f"{folder}: cannot save the screenshot ({exc.strerror or exc})")
            return None
        self.screenshots.append(path)
        self.notify(f"screenshot saved: {path}")
        return path

    def release(self) -> None:
        """Release the GL objects the app made (the screens release their own on exit)."""
        self.frame.text.release()
        self.frame.batch.release()
