"""One validator for every number read from a file or the command line (settings, stages, models, scores,
replays, simfiles, arguments).

A number from outside must be a real int or float (never a bool), finite as a float64 (a 400-digit integer is
not: ``float()`` of it overflows), and inside its range. ``-0.0`` comes back as ``0.0``.
"""

from __future__ import annotations

import math
from typing import Any

from game.messages import quoted

__all__ = ["NumberError", "finite_float", "bounded_int", "parse_finite"]


class NumberError(ValueError):
    """A value that is not a usable number; the message says what was expected and what was found."""


def _range_text(lo: float, hi: float, open_lo: bool, open_hi: bool) -> str:
    if hi == math.inf:
        return f"{'>' if open_lo else '>='} {lo:g}"
    if lo == -math.inf:
        return f"{'<' if open_hi else '<='} {hi:g}"
    return f"in {'(' if open_lo else '['}{lo:g}, {hi:g}{')' if open_hi else ']'}"


def finite_float(value: Any, lo: float = -math.inf, hi: float = math.inf, *, open_lo: bool = False,
                 open_hi: bool = False) -> float:
    """``value`` as a finite float in [lo, hi] (ends excluded where open); raises NumberError."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise NumberError(f"must be a number, got {quoted(value)}")
    try:
        number = float(value)
    except OverflowError:
        raise NumberError(f"must be a finite number, got an integer of {len(str(abs(value)))} digits") from None
    if not math.isfinite(number):
        raise NumberError(f"must be a finite number, got {quoted(value)}")
    if number < lo or number > hi or (open_lo and number == lo) or (open_hi and number == hi):
        raise NumberError(f"must be {_range_text(lo, hi, open_lo, open_hi)}, got {quoted(value)}")
    return number + 0.0  # -0.0 -> 0.0


def bounded_int(value: Any, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an int in [lo, hi] (a float is refused, even 3.0); raises NumberError."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise NumberError(f"must be an integer, got {quoted(value)}")
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        low = "-inf" if lo is None else str(lo)
        high = "inf" if hi is None else str(hi)
        raise NumberError(f"must be an integer in [{low}, {high}], got {quoted(value)}")
    return int(value)


def parse_finite(text: str, lo: float = -math.inf, hi: float = math.inf, *, open_lo: bool = False,
                 open_hi: bool = False) -> float:
    """A number written as text (a simfile field, an argument) checked like :func:`finite_float`."""
    if not isinstance(text, str) or len(text) > 64:
        raise NumberError(f"is not a number: {quoted(text)}")
    try:
        number = float(text)
    except ValueError:
        raise NumberError(f"is not a number: {quoted(text)}") from None
    return finite_float(number, lo, hi, open_lo=open_lo, open_hi=open_hi)
