"""Taking SDL's events off its queue as they arrive, each stamped with the moment it was taken.

pygame's events carry no usable time, so the time an event is judged at is the time it reaches the game:
the sooner it is taken off SDL's queue, the truer its stamp. The main loop calls :meth:`EventPump.pump`
between the stages of a frame and while it waits (SDL reads the window system's input on the main thread
only), and in live play a thread takes off every event other threads push (SDL's own device threads, a
test's or the bench's source) within a fraction of a millisecond, however long the frame's drawing takes.
The stamp is ``time.perf_counter()``, the timebase of the song clocks' ``at`` (``game.clock.input_time``).
"""

from __future__ import annotations

import sys
import threading
import time
from collections import deque
from collections.abc import Callable

import pygame

from game.threads import raise_priority

POLL_S = 0.0001  # the thread's sleep between looks at the queue
SWITCH_S = 0.0001  # the interpreter's thread switch interval while the thread runs (default 5 ms)


class EventPump:
    """The one taker of SDL's events; ``take`` hands them over in the order they arrived, each with
    ``event.stamp`` (seconds of ``timer``)."""

    def __init__(self, timer: Callable[[], float] = time.perf_counter) -> None:
        self.timer = timer
        self._lock = threading.Lock()
        self._taken: deque[pygame.event.Event] = deque()
        self._thread: threading.Thread | None = None
        self._running = threading.Event()
        self._switch: float | None = None
        self.priority = "not started"  # what the OS granted the thread ("fifo", "nice", "none")

    def pump(self) -> None:
        """Let SDL read the devices (main thread only) and take what it queued."""
        with self._lock:  # pygame's event calls never overlap (its event filter is not thread-safe)
            pygame.event.pump()
            self._take()

    def post(self, event: pygame.event.Event) -> None:
        """Post ``event`` into SDL's queue from any thread, never during another event call."""
        with self._lock:
            pygame.event.post(event)

    def take(self) -> list[pygame.event.Event]:
        """Every event taken so far, oldest first (pumping once more first)."""
        self.pump()
        with self._lock:
            events = list(self._taken)
            self._taken.clear()
        return events

    def wait_until(self, deadline: float, poll_s: float = 0.0005) -> None:
        """Sleep until ``timer()`` reaches ``deadline``, pumping all the while (a frame cap's wait)."""
        while (left := deadline - self.timer()) > 0:
            self.pump()
            time.sleep(min(poll_s, left))

    def start_thread(self) -> None:
        """Take pushed events on a thread of their own from now on (live play); idempotent."""
        if self._thread is not None:
            return
        self._switch = sys.getswitchinterval()
        sys.setswitchinterval(SWITCH_S)  # the thread gets the interpreter within SWITCH_S of waking
        self._running.set()
        self._thread = threading.Thread(target=self._run, name="event-pump", daemon=True)
        self._thread.start()

    def stop_thread(self) -> None:
        """Stop the thread (events then wait for the next ``pump``)."""
        if self._thread is None:
            return
        self._running.clear()
        self._thread.join()
        self._thread = None
        if self._switch is not None:
            sys.setswitchinterval(self._switch)

    def _run(self) -> None:
        self.priority = raise_priority()
        while self._running.is_set():
            try:
                self._drain()
            except pygame.error:  # the display went away: the main loop sees it and ends
                return
            time.sleep(POLL_S)

    def _drain(self) -> None:
        """Take everything queued (without pumping: safe off the main thread) and stamp it."""
        with self._lock:
            self._take()

    def _take(self) -> None:
        """(Holding the lock.) Take what SDL queued and stamp it with the moment it was taken."""
        events = pygame.event.get(pump=False)
        if not events:
            return
        stamp = self.timer()
        for event in events:
            event.stamp = stamp
        self._taken.extend(events)

    def inject(self, event: object) -> None:
        """Queue an event another thread stamped itself (an evdev pad's, with the kernel's time)."""
        with self._lock:
            self._taken.append(event)

