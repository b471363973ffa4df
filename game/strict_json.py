"""JSON for the player's files (scores, replays): NaN and Infinity are refused, as the JSON standard has them not;
text that holds lone surrogates (a file name that is not UTF-8) is written as ``\\uXXXX`` escapes, so the file is
UTF-8 and reads back to the same str."""

from __future__ import annotations

import json
import re
from typing import Any

__all__ = ["loads_finite", "dumps_exact"]

_SURROGATE = re.compile("[\ud800-\udfff]")


def loads_finite(text: str) -> Any:
    """``json.loads`` that raises ValueError on NaN, Infinity and -Infinity (Python accepts them by default)."""
    return json.loads(text, parse_constant=_reject_constant)


def dumps_exact(obj: Any, **options: Any) -> str:
    """``json.dumps`` (non-ASCII text kept as is, NaN refused) whose output always encodes as UTF-8.

    With ``ensure_ascii=False`` a lone surrogate would be written raw (not UTF-8); in JSON output such a
    character can only stand inside a string, where its ``\\uXXXX`` escape means the same.
    """
    text = json.dumps(obj, ensure_ascii=False, allow_nan=False, **options)
    return _SURROGATE.sub(lambda m: f"\\u{ord(m.group()):04x}", text)


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number")
