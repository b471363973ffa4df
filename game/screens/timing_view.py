"""Timing the player can see: the results screen's offset histogram, and the live early/late error bar.

The numbers are the report's: a histogram's mean and spread are ``timing_error_ms`` (the same offsets, the
same population standard deviation); the median is read from the same list.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from game.screens import ui
from game.screens.base import Frame

BINS = 41  # odd: one bin centred on zero
LATE_COLOR = (1.0, 0.55, 0.3, 1.0)
EARLY_COLOR = (0.35, 0.7, 1.0, 1.0)
BAR_SHOW_S = 3.0  # a hit's tick on the error bar fades over this
BAR_TICKS = 40


class Histogram(NamedTuple):
    """Offsets (ms, + = late) counted in equal bins over [-span, +span], with their summary."""

    counts: np.ndarray  # int per bin
    span_ms: float
    mean_ms: float
    median_ms: float
    std_ms: float
    hits: int


def histogram(offsets_ms: Sequence[float], span_ms: float, bins: int = BINS) -> Histogram:
    """Count ``offsets_ms`` in ``bins`` bins over +-``span_ms`` (offsets beyond go to the end bins)."""
    ms = np.asarray(offsets_ms, dtype=np.float64)
    edges = np.linspace(-span_ms, span_ms, bins + 1)
    counts = np.histogram(np.clip(ms, -span_ms, span_ms), bins=edges)[0]
    if not ms.size:
        return Histogram(counts, span_ms, 0.0, 0.0, 0.0, 0)
    return Histogram(counts, span_ms, float(ms.mean()), float(np.median(ms)), float(ms.std()), int(ms.size))


def early_late(ms: float) -> str:
    """How a mean offset reads: "+3.1 ms late", "-2.0 ms early", "on time"."""
    if abs(ms) < 0.05:
        return "on time"
    return f"{ms:+.1f} ms {'late' if ms > 0 else 'early'}"


def draw_histogram(frame: Frame, hist: Histogram, x: float, y: float, w: float, h: float) -> None:
    """Bars in a ``w`` x ``h`` box at (x, y): early (blue) left of the centre line, late (orange) right."""
    ui.rect(frame, x, y, w, h, (0.1, 0.1, 0.16, 0.9), radius=0.0)
    top = max(1, int(hist.counts.max()))
    bar_w = w / len(hist.counts)
    middle = len(hist.counts) // 2
    for i, count in enumerate(hist.counts):
        if count:
            bar_h = h * 0.92 * count / top
            color = ui.TEXT if i == middle else (EARLY_COLOR if i < middle else LATE_COLOR)
            ui.rect(frame, x + i * bar_w + 1, y + h - bar_h, max(1.0, bar_w - 2), bar_h, color, radius=0.0)
    ui.rect(frame, x + w / 2 - 1, y, 2, h, ui.DIM, radius=0.0)
    size = max(10, int(h * 0.2))
    frame.text.draw(f"-{hist.span_ms:.0f} ms early", x, y + h + 2, size, EARLY_COLOR, max_width=w * 0.45)
    frame.text.draw(f"late +{hist.span_ms:.0f} ms", x + w, y + h + 2, size, LATE_COLOR, anchor="topright",
                    max_width=w * 0.45)


def draw_life_graph(frame: Frame, points: Sequence[Sequence[float]], x: float, y: float, w: float, h: float) -> None:
    """The life meter over the song: a column per sample (green above a quarter, red below), in a box."""
    ui.rect(frame, x, y, w, h, (0.1, 0.1, 0.16, 0.9), radius=0.0)
    if len(points) < 2:
        return
    t = np.array([p[0] for p in points], dtype=np.float64)
    life = np.clip(np.array([p[1] for p in points], dtype=np.float64), 0.0, 1.0)
    span = max(t[-1] - t[0], 1e-9)
    columns = max(2, min(len(points), int(w / 3)))
    at = np.linspace(t[0], t[-1], columns)
    level = np.interp(at, t, life)
    col_w = w / columns
    for i, value in enumerate(level):
        if value > 0:
            color = (0.3, 1.0, 0.5, 0.9) if value > 0.25 else (1.0, 0.35, 0.3, 0.9)
            ui.rect(frame, x + i * col_w, y + h * (1 - value), max(1.0, col_w), h * value, color, radius=0.0)
    frame.text.draw(f"life  ({span:.0f} s)", x + 3, y + 2, max(9, int(h * 0.28)), ui.DIM, max_width=w - 6)


class ErrorBar:
    """The live indicator under the receptors: a tick per recent hit at its offset, early/late text for hits
    outside the best window, and the offset in ms in "ms" mode. Fed the frame's snapshot of one player."""

    def __init__(self, mode: str, span_s: float, w1_s: float) -> None:
        self.mode = mode
        self.span_s = span_s
        self.w1_s = w1_s
        self.ticks: deque[tuple[float, float]] = deque(maxlen=BAR_TICKS)  # (song time, offset s)
        self._seen: float | None = None

    def observe(self, judged_t: float | None, offset: float | None) -> None:
        """Take the snapshot's last judgment (time, offset), once."""
        if judged_t is None or offset is None or judged_t == self._seen:
            return
        self._seen = judged_t
        self.ticks.append((judged_t, offset))

    def draw(self, frame: Frame, cx: float, y: float, width: float, now: float) -> None:
        if self.mode == "off":
            return
        h = frame.height
        bar_h = max(4.0, h * 0.012)
        ui.rect(frame, cx - width / 2, y, width, bar_h, (0.1, 0.1, 0.16, 0.7), radius=0.0)
        ui.rect(frame, cx - 1, y - bar_h * 0.5, 2, bar_h * 2, ui.TEXT, radius=0.0)
        for t, offset in self.ticks:
            age = now - t
            if 0 <= age < BAR_SHOW_S:
                fx = max(-1.0, min(1.0, offset / self.span_s))
                color = (*(LATE_COLOR if offset > 0 else EARLY_COLOR)[:3], 1.0 - age / BAR_SHOW_S)
                ui.rect(frame, cx + fx * width / 2 - 1.5, y - bar_h * 0.6, 3, bar_h * 2.2, color, radius=0.0)
        if not self.ticks:
            return
        t, offset = self.ticks[-1]
        if now - t < 0.6 and abs(offset) > self.w1_s:
            word = "LATE" if offset > 0 else "EARLY"
            label = f"{word} {offset * 1000:+.0f} ms" if self.mode == "ms" else word
            frame.text.draw(label, cx, y + bar_h * 1.8, max(9, int(h * 0.03)),
                            LATE_COLOR if offset > 0 else EARLY_COLOR, anchor="midtop", max_width=width)
