"""Numbers read from simfile tags, each through ``game.numeric``.

Timing lists (``#BPMS``, ``#STOPS``, ``#DELAYS``, ``#WARPS``, ``#FAKES``: ``beat=value,...``) and ``#OFFSET``
raise :class:`FieldError` naming the tag and the entry; soft tags (``#SAMPLESTART``, ``#METER``, ...) give
None and the caller warns. Bounds are where a value stops making musical sense: no song lasts a day, and
StepMania itself writes a warp of 99,999,999 beats to mean "to the end of the chart". Beats are rounded to
StepMania's tick (1/48 beat) from the float, never through an exact Fraction of the text (``1e-99999999``
would take minutes and gigabytes there).
"""

from __future__ import annotations

import math
import re

from game.messages import quoted
from game.numeric import NumberError, parse_finite

__all__ = ["FieldError", "MAX_BEAT", "MAX_BPM", "MAX_SECONDS", "beat_rows", "beat_values", "soft_number",
           "tag_number"]

MAX_SECONDS = 86_400.0  # offsets, stops, delays, note times: a day
MAX_BEAT = 1e9  # beats and warp/fake lengths
MAX_BPM = 1e12  # StepMania reads a BPM above 9,999,999 as a warp: huge ones are legal
TICKS_PER_BEAT = 48
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|infinity|nan)", re.IGNORECASE)


class FieldError(ValueError):
    """A tag whose numbers cannot be used; the message names the tag and the entry."""


def _number(text: str, lo: float, hi: float) -> float:
    """A finite number in [lo, hi]; NumberError otherwise (the caller names the tag)."""
    text = text.strip()
    if _is_number(text):
        if len(text) > 64:
            raise NumberError(f"is written with {len(text):,} characters; a number needs at most 64")
        if not math.isfinite(float(text)):
            raise NumberError("is not a finite number")  # nan, inf, 1e309
    return parse_finite(text, lo, hi)


def _is_number(text: str) -> bool:
    """Whether ``text`` is written as a number at all (even one out of range, ``nan`` or ``1e309``)."""
    return _NUMBER.fullmatch(text.strip()) is not None


def tag_number(text: str | None, tag: str, lo: float, hi: float, default: float = 0.0) -> float:
    """A single-number tag (``#OFFSET``); ``default`` when empty."""
    if text is None or not text.strip():
        return default
    if not _is_number(text):
        raise FieldError(f"#{tag} is not a number: {quoted(text)}")
    try:
        return _number(text, lo, hi)
    except NumberError as exc:
        raise FieldError(f"#{tag} {exc}") from None


def beat_values(text: str | None, tag: str, value_range: tuple[float, float], unit: str, *,
                tick_values: bool = False) -> list[tuple[float, float]]:
    """A ``beat=value`` list as float pairs in file order; beats (and, with ``tick_values``, values that are
    beat lengths) rounded to the tick. An entry that is not two numbers, or one out of range, is refused."""
    pairs: list[tuple[float, float]] = []
    if text is None or not text.strip():
        return pairs
    for entry in text.split(","):
        parts = entry.strip().split("=")
        if len(parts) != 2 or not all(_is_number(p) for p in parts):
            raise FieldError(f"#{tag} is not a list of beat=number pairs: {quoted(entry.strip())}")
        try:
            beat = _number(parts[0], -MAX_BEAT, MAX_BEAT)
        except NumberError as exc:
            raise FieldError(f"#{tag} {quoted(entry.strip())}: the beat {exc}") from None
        try:
            value = _number(parts[1], *value_range)
        except NumberError as exc:
            raise FieldError(f"#{tag} {quoted(entry.strip())}: the {unit} {exc}") from None
        pairs.append((_tick(beat), _tick(value) if tick_values else value))
    return pairs


def beat_rows(text: str | None, least: int, most: int, bound: float = MAX_BEAT
              ) -> tuple[list[tuple[float, ...]], list[str]]:
    """A ``beat=a=b...`` list: of each entry with at least ``least`` fields, its first ``most`` as numbers in
    [-bound, bound], the beat rounded to the tick; and the entries left out (too few fields, or not numbers), cut,
    for the caller's one warning. For display-only tags (#SCROLLS, #SPEEDS), which StepMania skips entry by entry
    and whose extra fields it never reads."""
    rows: list[tuple[float, ...]] = []
    skipped: list[str] = []
    for entry in (text or "").split(","):
        numbers = entry.strip().split("=")
        if not entry.strip():
            continue
        try:
            if len(numbers) < least:
                raise NumberError("too few fields")
            values = [_number(n, -bound, bound) for n in numbers[:most]]
        except NumberError:
            skipped.append(quoted(entry.strip()))
            continue
        rows.append((_tick(values[0]), *values[1:]))
    return rows, skipped


def _tick(beat: float) -> float:
    """A beat rounded to the nearest 1/48 (ties to even, as simfile's Beat does)."""
    return round(beat * TICKS_PER_BEAT) / TICKS_PER_BEAT + 0.0


def soft_number(text: str | None, lo: float = -math.inf, hi: float = math.inf) -> float | None:
    """A number in [lo, hi], or None when the text is not one (the caller warns or falls back)."""
    try:
        return _number(text or "", lo, hi)
    except NumberError:
        return None
