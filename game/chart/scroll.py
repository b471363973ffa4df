"""Where StepMania draws each arrow: the speed mods and a chart's #SCROLLS and #SPEEDS (GL-free, numpy).

As ``ArrowEffects::GetYOffset`` (StepMania 5 and ITGmania alike), an arrow's distance from its receptor, in
spacings of ``ArrowSpacing`` = 64 pixels of StepMania's 480-pixel-high screen:

* XMod ``n``: ``(D(note beat) - D(song beat)) * speed% * n``, where ``D`` is the displayed beat of #SCROLLS and
  ``speed%`` the #SPEEDS factor at the song's position (``TimingData::GetDisplayedSpeedPercent``);
* MMod ``m``: an XMod of ``m / read BPM``, the read BPM being the song's top display BPM capped at
  ``MModHighCap`` (600) (``Player::Init``);
* CMod ``c``: ``(note seconds - song seconds) * c / 60``: constant speed, blind to BPM changes, stops, scrolls and
  speeds.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from game.chart.notes import NoteKind
from game.numeric import NumberError, parse_finite

if TYPE_CHECKING:
    from game.chart.notes import NoteTrack
    from game.chart.timing import TimingMap

__all__ = ["ARROW_SPACING", "SM_SCREEN_HEIGHT", "MMOD_HIGH_CAP", "SpeedMod", "ChartScroll", "ArrowScroller",
           "pixels_per_spacing", "read_bpm"]

ARROW_SPACING = 64.0  # Themes/_fallback/metrics.ini [ArrowEffects] ArrowSpacing: pixels a beat at 1x
SM_SCREEN_HEIGHT = 480.0  # [Common] ScreenHeight: the screen those pixels are measured on
MMOD_HIGH_CAP = 600.0  # [Player] MModHighCap: the highest read BPM of an MMod
X_RANGE = (0.1, 20.0)
BPM_RANGE = (10.0, 5000.0)  # CMod and MMod scroll BPMs
_MOD = re.compile(r"\s*(?:(?P<x>[0-9.eE+-]+)\s*[xX]|(?P<kind>[cCmM])\s*(?P<bpm>[0-9.eE+-]+))\s*")
_KINDS = ("x", "c", "m")


def pixels_per_spacing(height: float) -> float:
    """StepMania's 64 pixels a beat at 1x, scaled from its 480-pixel screen to ``height``."""
    return ARROW_SPACING * height / SM_SCREEN_HEIGHT


def read_bpm(display_bpm_max: float) -> float:
    """The BPM an MMod reads a song at: its top display BPM, at most MModHighCap (60 for a song without one)."""
    return min(display_bpm_max, MMOD_HIGH_CAP) if display_bpm_max > 0 else 60.0


@dataclass(frozen=True)
class SpeedMod:
    """One player's speed mod: ``x`` (a multiplier), ``c`` (constant, a scroll BPM) or ``m`` (a top BPM)."""

    kind: str
    value: float

    @classmethod
    def parse(cls, text: str) -> SpeedMod:
        """``2x``, ``1.5x``, ``C450``, ``M600`` (as StepMania writes them); ValueError naming what is wrong."""
        match = _MOD.fullmatch(text) if isinstance(text, str) and len(text) <= 32 else None
        if match is None:
            raise ValueError(f"{text!r} is not a speed mod (write 2x, C450 or M600)")
        kind = "x" if match["x"] is not None else match["kind"].lower()
        lo, hi = X_RANGE if kind == "x" else BPM_RANGE
        try:
            value = parse_finite(match["x"] if kind == "x" else match["bpm"], lo, hi)
        except NumberError as exc:
            raise ValueError(f"speed mod {text!r}: the {'multiplier' if kind == 'x' else 'BPM'} {exc}") from None
        return cls(kind, value)

    def __str__(self) -> str:
        return f"{self.value:g}x" if self.kind == "x" else f"{self.kind.upper()}{self.value:g}"

    def multiplier(self, read_at: float) -> float:
        """The XMod this mod is on a song read at ``read_at`` BPM (CMods have none)."""
        return self.value if self.kind == "x" else self.value / read_at

    def stepped(self, direction: int, big: bool) -> SpeedMod:
        """One step faster or slower (x: 0.25, Shift 1; C and M: 10 BPM, Shift 100), kept in range."""
        step = (1.0 if big else 0.25) if self.kind == "x" else (100.0 if big else 10.0)
        lo, hi = X_RANGE if self.kind == "x" else BPM_RANGE
        value = round((self.value + direction * step) / step) * step
        return SpeedMod(self.kind, round(min(hi, max(lo, value)), 6))

    def next_kind(self, direction: int = 1) -> SpeedMod:
        """The same speed at 200 BPM as the next kind (x -> C -> M -> x): 2x, C400, M400."""
        kind = _KINDS[(_KINDS.index(self.kind) + direction) % len(_KINDS)]
        bpm = self.value * 200.0 if self.kind == "x" else self.value
        value = round(bpm / 200.0 * 4) / 4 if kind == "x" else round(bpm / 10.0) * 10.0
        lo, hi = X_RANGE if kind == "x" else BPM_RANGE
        return SpeedMod(kind, min(hi, max(lo, value)))


class ChartScroll:
    """A chart's #SCROLLS (displayed beats) and #SPEEDS (a factor of the song position), as StepMania keeps them:
    a later segment on the same beat replaces an earlier one; the first segment's ratio reaches back to beat 0."""

    def __init__(self, timing: TimingMap | None = None, scrolls: Sequence[tuple[float, float]] = (),
                 speeds: Sequence[tuple[float, float, float, bool]] = ()) -> None:
        scroll_rows = _last_per_beat([(b, (r,)) for b, r in scrolls]) or [(0.0, (1.0,))]
        self.scroll_beats = np.array([b for b, _ in scroll_rows])
        self.scroll_ratios = np.array([v[0] for _, v in scroll_rows])
        # PlayerState's m_CacheDisplayedBeat (Player.cpp GenerateCacheDataStructure).
        shown, last_beat, last_ratio, out = 0.0, 0.0, 1.0, []
        for beat, ratio in zip(self.scroll_beats.tolist(), self.scroll_ratios.tolist(), strict=True):
            shown += (beat - last_beat) * last_ratio
            last_beat, last_ratio = beat, ratio
            out.append(shown)
        self.scroll_shown = np.array(out)
        self.monotonic = bool((self.scroll_ratios >= 0).all())
        speed_rows = _last_per_beat([(b, (r, d, s)) for b, r, d, s in speeds])
        self.speeds = tuple((b, *v) for b, v in speed_rows)
        self._speed_beats = np.array([b for b, _ in speed_rows])
        self._speed_spans = _speed_spans(speed_rows, timing) if speed_rows else []

    @property
    def changes(self) -> bool:
        """Whether the arrows move other than at the chart's beats (any scroll or speed other than 1)."""
        return bool((self.scroll_ratios != 1.0).any() or any(r != 1.0 for _, r, _, _ in self.speeds))

    def displayed_beat(self, beats: np.ndarray | float) -> np.ndarray | float:
        """The beat an arrow is drawn at (ArrowEffects' GetDisplayedBeat)."""
        b = np.asarray(beats, dtype=np.float64)
        i = np.maximum(np.searchsorted(self.scroll_beats, b, side="right") - 1, 0)
        out = self.scroll_shown[i] + self.scroll_ratios[i] * (b - self.scroll_beats[i])
        return float(out) if out.ndim == 0 else out

    def speed_percent(self, beat: float, seconds: float) -> float:
        """The #SPEEDS factor at a song position: each speed eases from the one before over its length."""
        if not self.speeds:
            return 1.0
        i = max(int(np.searchsorted(self._speed_beats, beat, side="right")) - 1, 0)
        ratio = self.speeds[i][1]
        start, end = self._speed_spans[i]
        first_eases = self.speeds[0][2] > 0
        if i == 0 and first_eases and seconds < start:
            return 1.0
        if end >= seconds and (i > 0 or first_eases):
            prior = 1.0 if i == 0 else self.speeds[i - 1][1]
            used = 1.0 if end == start else (seconds - start) / (end - start)
            return prior + used * (ratio - prior)
        return ratio


def _last_per_beat(rows: Sequence[tuple[float, tuple]]) -> list[tuple[float, tuple]]:
    """Rows sorted by beat (stable), only the last of each beat kept."""
    out: dict[float, tuple] = {}
    for beat, values in sorted(rows, key=lambda r: r[0]):
        out[beat] = values
    return sorted(out.items())


def _speed_spans(rows: list[tuple[float, tuple]], timing: TimingMap | None) -> list[tuple[float, float]]:
    """Each speed's start and end in song seconds: from when its beat is reached (before a delay on it) to its
    length later, in seconds or in beats."""
    if timing is None:
        raise ValueError("#SPEEDS need the chart's timing")
    delays = dict(timing.delays)

    def reached(beat: float) -> float:
        return float(timing.seconds_at(beat)) - delays.get(beat, 0.0)

    spans = []
    for beat, (_, length, in_seconds) in rows:
        start = reached(beat)
        spans.append((start, start + length if in_seconds else reached(beat + length)))
    return spans


class ArrowScroller:
    """One player's arrows: each note's distance from the receptors (in spacings) at a song position.

    What depends only on the notes (their displayed beats) is computed once; a frame works on the notes near the
    receptors only, found by a binary search when the arrows keep their order (no negative scroll)."""

    def __init__(self, notes: NoteTrack, scroll: ChartScroll, mod: SpeedMod, read_at: float) -> None:
        self.notes, self.scroll, self.mod = notes, scroll, mod
        self.k = mod.value / 60.0 if mod.kind == "c" else mod.multiplier(read_at)
        self.head = np.asarray(scroll.displayed_beat(notes.beat), dtype=np.float64)
        self.tail = np.asarray(scroll.displayed_beat(notes.end_beat), dtype=np.float64)
        self.holds = np.flatnonzero(notes.mask(NoteKind.HOLD, NoteKind.ROLL))

    def factor(self, beat: float, seconds: float) -> tuple[float, float]:
        """(origin, scale): a note at ``x`` (displayed beat, or seconds for a CMod) is ``(x - origin) * scale``
        spacings from the receptors."""
        if self.mod.kind == "c":
            return seconds, self.k
        return float(self.scroll.displayed_beat(beat)), self.scroll.speed_percent(beat, seconds) * self.k

    def _keys(self) -> tuple[np.ndarray, np.ndarray]:
        return (self.notes.time, self.notes.end_time) if self.mod.kind == "c" else (self.head, self.tail)

    def visible(self, beat: float, seconds: float, before: float, after: float) -> tuple[np.ndarray, np.ndarray]:
        """The notes whose heads lie between ``before`` spacings past the receptors and ``after`` below them, and
        their offsets."""
        origin, scale = self.factor(beat, seconds)
        head, _ = self._keys()
        if scale > 0 and (self.mod.kind == "c" or self.scroll.monotonic):
            lo = np.searchsorted(head, origin - before / scale, side="left")
            hi = np.searchsorted(head, origin + after / scale, side="right")
            idx = np.arange(lo, hi)
        else:
            idx = np.arange(len(head))
        offsets = (head[idx] - origin) * scale
        keep = (offsets >= -before) & (offsets <= after)
        return idx[keep], offsets[keep]

    def hold_offsets(self, beat: float, seconds: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every hold and roll: indices, head offsets and tail offsets."""
        origin, scale = self.factor(beat, seconds)
        head, tail = self._keys()
        idx = self.holds
        return idx, (head[idx] - origin) * scale, (tail[idx] - origin) * scale
