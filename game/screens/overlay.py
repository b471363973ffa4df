"""What the app draws over every screen: the F3 frame-time overlay, short messages, and F12 screenshots."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from game.atomic import write_png_atomic
from game.screens import ui
from game.screens.base import Frame

SAMPLE_FRAMES = 60  # the overlay averages this many frames
REFRESH_S = 0.25  # its text changes at most this often (each new string is a texture)
MESSAGE_S = 3.0  # a message stays this long


@dataclass
class FrameStats:
    """Wall-clock frame times of the last frames, and the text the overlay shows for them."""

    times: deque[float] = field(default_factory=lambda: deque(maxlen=SAMPLE_FRAMES + 1))
    text: str = ""
    _shown_at: float = -1e9

    def tick(self, wall_s: float) -> None:
        """Record the wall time at which a frame was drawn."""
        self.times.append(wall_s)

    def summary(self) -> tuple[float, float, float]:
        """(frames per second, mean ms per frame, worst ms per frame) over the sampled frames."""
        if len(self.times) < 2:
            return 0.0, 0.0, 0.0
        steps = np.diff(np.asarray(self.times))
        mean = float(steps.mean())
        return (1.0 / mean if mean > 0 else 0.0), mean * 1000.0, float(steps.max()) * 1000.0

    def refresh(self, wall_s: float, passes: list[str] | None) -> str:
        """The overlay's text, recomputed at most every ``REFRESH_S``."""
        if wall_s - self._shown_at >= REFRESH_S:
            fps, mean_ms, worst_ms = self.summary()
            stage = f"   passes: {', '.join(passes)}" if passes else ""
            self.text = f"{fps:5.1f} fps   {mean_ms:5.1f} ms/frame   worst {worst_ms:5.1f} ms{stage}"
            self._shown_at = wall_s
        return self.text


def draw_overlay(frame: Frame, text: str) -> None:
    """The frame-time line in the top-left corner, on a dark strip."""
    size = max(10, int(frame.height * 0.035))
    room = frame.width - 12
    w, h = frame.text.measure(text, size, max_width=room)
    ui.rect(frame, 2, 2, w + 8, h + 4, (0.0, 0.0, 0.0, 0.7), radius=2.0)
    frame.text.draw(text, 6, 4, size, (0.6, 1.0, 0.6, 1.0), max_width=room)


def draw_messages(frame: Frame, messages: list[tuple[str, float]], wall_s: float) -> None:
    """The messages still fresh at ``wall_s``, newest at the bottom, fading out."""
    size = max(10, int(frame.height * 0.032))
    room = frame.width - 16
    y = frame.height * 0.93 - size * 1.6  # above the screens' help lines
    for text, at in reversed(messages):
        age = wall_s - at
        if not 0.0 <= age < MESSAGE_S:
            continue
        alpha = min(1.0, (MESSAGE_S - age) * 2.0)
        w, h = frame.text.measure(text, size, max_width=room)
        ui.rect(frame, 4, y - 2, w + 8, h + 4, (0.0, 0.0, 0.0, 0.7 * alpha), radius=2.0)
        frame.text.draw(text, 8, y, size, (*ui.TEXT[:3], alpha), max_width=room)
        y -= size * 1.5


def screenshot_path(folder: Path, when: datetime | None = None) -> Path:
    """A new file name in ``folder``: the UTC time to the millisecond, with a counter when it is taken."""
    stamp = (when or datetime.now(UTC)).strftime("%Y%m%d-%H%M%S-%f")[:-3]
    path = folder / f"cam2dance-{stamp}.png"
    n = 1
    while path.exists():
        n += 1
        path = folder / f"cam2dance-{stamp}-{n}.png"
    return path


def save_screenshot(rgb: np.ndarray, folder: Path) -> Path:
    """Write ``rgb`` (h, w, 3 uint8, top row first) as a PNG in ``folder``, atomically; raises OSError."""
    folder.mkdir(parents=True, exist_ok=True)
    path = screenshot_path(folder)
    write_png_atomic(path, rgb)
    return path
