"""What the screen tour records and the clocks it runs on: its report (screens, frames, PNGs, crashes), the
manual UI clock and the song clock it hands to plays."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from game.app import App
    from game.audio.music import MusicPlayer

DEFAULT_SIZE = (640, 360)
LEG_FRAME_LIMIT = 6000  # a leg still running after this many frames has lost its way
TRACEBACK_LINES = 8  # the innermost frames of the project's code in a crash's traceback, kept in the report


class TourError(RuntimeError):
    """A leg did not find the screen its script expected (the tour lost its way; no crash)."""


class TourClock:
    """The tour's one clock, UI and song time: whole frames of a step the script may change (fast-forward)."""

    def __init__(self, fps: float) -> None:
        self.normal_dt = self.dt = 1.0 / fps
        self._base = 0.0
        self._frames = 0

    def now(self) -> float:
        return self._base + self._frames * self.dt

    def step(self) -> None:
        self._frames += 1

    def set_step(self, dt: float | None) -> None:
        """From now on each frame advances ``dt`` seconds (None: the normal step, one frame at ``fps``)."""
        self._base, self._frames, self.dt = self.now(), 0, self.normal_dt if dt is None else float(dt)

    def song_clock(self, music: MusicPlayer | None, user_offset_ms: float) -> TourSongClock:
        """A song clock on this clock (the Services hook of live play, calibration and replays)."""
        return TourSongClock(self, user_offset_ms)


class TourSongClock:
    """Song time on the tour clock, with the player's audio offset, as the audio clock would count it."""

    def __init__(self, clock: TourClock, user_offset_ms: float) -> None:
        self.clock = clock
        self.user_offset_ms = user_offset_ms
        self._t0 = clock.now()
        self._start = 0.0
        self._stopped: float | None = 0.0

    def start(self, start_s: float = 0.0) -> None:
        self._t0, self._start, self._stopped = self.clock.now(), start_s, None

    def now(self) -> float:
        if self._stopped is not None:
            return self._stopped
        return self._start + (self.clock.now() - self._t0) - self.user_offset_ms / 1000.0

    def stop(self) -> None:
        self._stopped = self.now()


def safe_text(text: str) -> str:
    """``text`` printable on any stdout: lone surrogates and the like as backslash escapes."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


@dataclass
class TourRecord:
    """What the tour saw: frames checked, PNGs written, screens visited, each leg's outcome."""

    out: Path
    size: tuple[int, int]
    every: int = 0
    jpeg: bool = False  # frames as JPEG (a gallery small enough to commit) instead of PNG
    frames: int = 0
    bad_frames: list[dict[str, Any]] = field(default_factory=list)
    pngs: list[str] = field(default_factory=list)
    visits: list[str] = field(default_factory=list)  # the top screen's class, each time it changed
    legs: list[dict[str, Any]] = field(default_factory=list)
    notes: dict[str, Any] = field(default_factory=dict)  # what the scripts measured on the way
    _last_top: object = None

    def frame(self, app: App, leg: str) -> None:
        """Check the frame just drawn (before the swap); write its PNG on a new visit or on the grid."""
        import numpy as np

        rgb = app.window.read_rgb()
        top = app.top
        name = type(top).__name__
        problems = [f"GL error 0x{code:04x}" for code in app.window.ctx.errors()]
        w, h = self.size
        if rgb.shape != (h, w, 3):
            problems.append(f"frame of shape {rgb.shape}, not {(h, w, 3)}")
        elif rgb.dtype.kind == "f" and not np.isfinite(rgb).all():
            problems.append("frame not finite")
        elif (rgb == rgb[0, 0]).all():
            problems.append(f"frame is one flat colour {tuple(int(c) for c in rgb[0, 0])}")
        if problems:
            self.bad_frames.append({"frame": self.frames, "leg": leg, "screen": name, "problems": problems})
        if top is not self._last_top:
            self._last_top = top
            self.visits.append(name)
            self.snap(rgb, f"{leg}-{name}")
        elif self.every and self.frames % self.every == 0:
            self.snap(rgb, f"{leg}-{name}")
        self.frames += 1

    def snap(self, rgb: Any, label: str) -> None:
        from game.atomic import write_png_atomic

        name = f"{len(self.pngs):04d}-{label}.{'jpg' if self.jpeg else 'png'}"
        write_png_atomic(self.out / name, rgb, "JPEG" if self.jpeg else "PNG")
        self.pngs.append(name)

    def gallery(self) -> str:
        """index.html: every PNG in order with its caption (leg, and the screen or state it shows)."""
        from html import escape

        items = []
        for name in self.pngs:
            _, leg, label = (name[:-4].split("-", 2) + ["", ""])[:3]
            caption = f"{leg}: {label.replace('-', ' ')}"
            items.append(f'<figure><a href="{escape(name)}"><img src="{escape(name)}" loading="lazy" '
                         f'alt="{escape(caption)}"></a><figcaption>{escape(caption)}</figcaption></figure>')
        style = ("body{font-family:sans-serif;background:#111;color:#ddd}figure{display:inline-block;margin:6px;"
                 "width:32%}img{width:100%}figcaption{font-size:13px}")
        return ("<!doctype html><html><head><meta charset='utf-8'><title>Cam2Dance screen tour</title>"
                f"<style>{style}</style></head><body><h1>Cam2Dance screen tour</h1><p>{len(self.pngs)} frames, "
                f"{len(set(self.visits))} screens, {self.frames} frames checked, {len(self.bad_frames)} bad.</p>"
                + "".join(items) + "</body></html>\n")

    @property
    def ok(self) -> bool:
        return not self.bad_frames and all(leg["error"] is None for leg in self.legs)
