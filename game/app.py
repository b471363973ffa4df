"""The one main loop: a clock, a screen stack, the window and its renderer.

Screens never loop themselves; the app polls the window, hands events to the top
screen, updates it with the clock's time and draws it. Headless runs use a manual
clock, so every frame's time is exact and runs are deterministic.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import pygame

from game.screens.base import Frame, Screen

if TYPE_CHECKING:
    from game.audio.music import MusicPlayer
    from game.config import Settings
    from game.render.window import Window
    from game.services import Services


class Clock(Protocol):
    """What the app asks for time: seconds, monotonic."""

    def now(self) -> float: ...


class WallClock:
    """The monotonic clock of the machine, in seconds since creation."""

    def __init__(self) -> None:
        self._t0 = time.perf_counter()

    def now(self) -> float:
        return time.perf_counter() - self._t0


@dataclass
class App:
    """Owns the loop. ``clock`` gives UI time; ``step`` advances a manual clock once per frame."""

    window: Window
    clock: Clock
    services: Services
    step: Callable[[], None] | None = None
    frame_hook: Callable[[App, int], None] | None = None
    stack: list[Screen] = field(default_factory=list)
    frames: int = 0
    running: bool = True
    log: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        from game.render.batch2d import Batch2D
        from game.render.text import TextRenderer

        ctx = self.window.ctx
        w, h = self.window.size
        batch = Batch2D(ctx)
        self.frame = Frame(ctx=ctx, batch=batch, text=TextRenderer(ctx, batch=batch), width=w, height=h)

    @property
    def settings(self) -> Settings:
        return self.services.settings

    @property
    def music(self) -> MusicPlayer | None:
        return self.services.music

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
        while self.running and self.stack and (max_frames is None or self.frames < max_frames):
            now = self.clock.now()
            for event in self.window.events():
                if event.type == pygame.QUIT:
                    self.running = False
                elif self.top is not None:
                    self.top.handle(event)
            top = self.top
            if top is None or not self.running:
                break
            top.update(now)
            if self.top is top:
                self.window.ctx.begin_frame()
                top.draw(self.frame)
                if self.frame_hook is not None:
                    self.frame_hook(self, self.frames)
                self.window.swap()
                self.frames += 1
            if self.step is not None:
                self.step()
        while self.stack:
            self.stack.pop().on_exit()
        return self.frames

    def release(self) -> None:
        """Release the GL objects the app made (the screens release their own on exit)."""
        self.frame.text.release()
        self.frame.batch.release()
