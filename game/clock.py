"""The one clock protocol, the plain clocks, and the one rule that stamps an input with song time.

Every time in the game comes from a :class:`Clock`: the app's UI time (a :class:`WallClock`, or a
:class:`ManualClock` stepped once a frame in headless runs) and a play's song time (the audio clock,
``game.audio.music.AudioSongClock``, or a :class:`FrameSongClock` over the app's manual clock). A play reads
its song clock once a frame and hands that time down (``game.plays.Play.tick``); an input event read
between frames is stamped by :func:`input_time` alone. Real-time clocks also say what they read at an
earlier instant of ``time.perf_counter`` (``at``), the timebase input events are stamped on
(``game.sdl.pump``). Plain Python: no GL, no pygame.
"""

from __future__ import annotations

import math
import time
from typing import Protocol


class Clock(Protocol):
    """Seconds, never going back while it runs."""

    def start(self, start_s: float = 0.0) -> None:
        """Run from ``start_s`` now (a song clock also starts its music there)."""
        ...

    def now(self) -> float:
        """The current time in seconds."""
        ...

    def stop(self) -> None:
        """Stop what the clock drives (the music); ``now`` is not read again before the next ``start``."""
        ...


class WallClock:
    """The monotonic clock of the machine: seconds since creation (or since ``start``)."""

    def __init__(self) -> None:
        self._t0 = time.perf_counter()

    def start(self, start_s: float = 0.0) -> None:
        self._t0 = time.perf_counter() - start_s

    def now(self) -> float:
        return time.perf_counter() - self._t0

    def at(self, stamp: float) -> float:
        """The time this clock read at ``time.perf_counter() == stamp`` (an input event's stamp)."""
        return stamp - self._t0

    def stop(self) -> None:
        pass


class ManualClock:
    """Time advanced by whole frames: ``start + frame / fps`` (no accumulated float deltas)."""

    def __init__(self, fps: float, start: float = 0.0) -> None:
        if not (math.isfinite(fps) and fps > 0):  # inf would make every frame the same instant: no end
            raise ValueError(f"fps must be a positive finite number, not {fps!r}")
        self.fps = float(fps)
        self.frame = 0
        self._origin = float(start)  # the time at frame ``_frame0``
        self._frame0 = 0

    def start(self, start_s: float = 0.0) -> None:
        """Read ``start_s`` at the current frame (the frame count runs on)."""
        self._origin = float(start_s)
        self._frame0 = self.frame

    def now(self) -> float:
        """The time of the current frame."""
        return self._origin + (self.frame - self._frame0) / self.fps

    def step(self, frames: int = 1) -> float:
        """Advance by ``frames`` and return the new time."""
        self.frame += frames
        return self.now()

    def stop(self) -> None:
        pass


class FrameSongClock:
    """Song time counted in whole frames of a manual clock (the app's): exact and deterministic."""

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


def input_time(clock: Clock, event: object = None) -> float:
    """The song time an input ``event`` is judged at: the one stamping rule of the game.

    An event stamped when it reached the game (``event.stamp``, seconds of ``time.perf_counter``: the event
    pump's, or a pad thread's kernel time mapped there) is placed on a real-time clock at that instant, so
    it does not wait for the frame that reads it. A clock counted in frames (headless runs) has no ``at``: an
    event is judged at the frame that reads it, the same on every run.
    """
    stamp = getattr(event, "stamp", None)
    at = getattr(clock, "at", None)
    if stamp is None or at is None:
        return clock.now()
    return min(at(stamp), clock.now())
