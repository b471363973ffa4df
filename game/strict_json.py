"""JSON for the player's files (scores, replays): NaN and Infinity are refused, as the JSON standard has them not."""

from __future__ import annotations

import json
from typing import Any


def loads_finite(text: str) -> Any:
    """``json.loads`` that raises ValueError on NaN, Infinity and -Infinity (Python accepts them by default)."""
    return json.loads(text, parse_constant=_reject_constant)


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number")
