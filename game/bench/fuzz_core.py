"""The fuzz campaigns' shared parts: the ``damaged`` input strategy, a ``Campaign`` and its ``FuzzResult``, and
the checks every target uses (the message names the file, on one short line). The targets live in
:mod:`game.bench.fuzz` (files), :mod:`game.bench.fuzz_saved` (the player's files) and
:mod:`game.bench.fuzz_media` (text, images); all of them import from here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Campaign", "FuzzResult", "damaged"]

# Bytes that matter to the formats under test (separators, quotes, signs, digits), mixed with random ones.
_SPECIAL = list(b"#:;,=.-+0123456789/\\[]{}\"'\n\r\t ") + [0, 0xFF, 0xC3]
_OPENERS = (b"[", b"{", b'{"a":', b"a=[", b"{a=")


def damaged(base: bytes, max_edits: int = 6, tokens: tuple[bytes, ...] = ()) -> Any:
    """A hypothesis strategy: mostly ``base`` after 1..max_edits random edits; now and then random bytes or text.

    One of the edits is deep nesting: recursive parsers must not overflow the stack. ``tokens`` are inserted
    and put in place of spans as well (hostile numbers and names, say).
    """
    from hypothesis import strategies as st

    payload = st.binary(max_size=12) | st.lists(st.sampled_from(_SPECIAL), max_size=12).map(bytes)
    if tokens:
        payload = payload | st.sampled_from(tokens)
    kinds = ("delete", "insert", "replace", "repeat", "truncate", "swap", "nest")

    def edit(draw: Callable[[Any], Any], data: bytes) -> bytes:
        at, span, kind = draw(st.integers(0, len(data))), draw(st.integers(0, 16)), draw(st.sampled_from(kinds))
        if kind == "delete":
            return data[:at] + data[at + span:]
        if kind == "insert":
            return data[:at] + draw(payload) + data[at:]
        if kind == "replace":
            return data[:at] + draw(payload) + data[at + span:]
        if kind == "repeat":
            return data[:at] + data[at:at + span] * draw(st.integers(2, 50)) + data[at:]
        if kind == "nest":
            return data[:at] + draw(st.sampled_from(_OPENERS)) * draw(st.integers(100, 5000)) + data[at:]
        if kind == "truncate":
            return data[:at]
        a, b = sorted((at, draw(st.integers(0, len(data)))))  # swap two spans
        return data[:a] + data[b:b + span] + data[a + span:b] + data[a:a + span] + data[b + span:]

    @st.composite
    def edited(draw: Callable[[Any], Any]) -> bytes:
        data = base
        for _ in range(draw(st.integers(1, max_edits))):
            data = edit(draw, data)
        return data

    text = st.text(max_size=200).map(lambda s: s.encode("utf-8", "surrogatepass"))
    return st.one_of(edited(), edited(), edited(), st.binary(max_size=200), text)


@dataclass(frozen=True)
class Campaign:
    """One target: the file that gets damaged, its valid contents, and the check of one load."""

    name: str
    path: Path
    base: bytes
    check: Callable[[Path], str | None]  # None: a sound item or a clear error; else the problem
    max_edits: int = 6
    examples: tuple[bytes, ...] = ()  # inputs tried before the random ones (earlier finds, each field's cases)
    tokens: tuple[bytes, ...] = ()  # pieces the random edits also insert (see ``damaged``)
    strategy: Callable[[], Any] | None = None  # a hypothesis strategy of whole inputs instead of damaged copies
    cleanup: Callable[[], None] = lambda: None  # releases what the target made (GL objects), after the run


@dataclass
class FuzzResult:
    """What one campaign found."""

    target: str
    cases: int = 0
    failures: int = 0
    seconds: float = 0.0
    slowest_case_ms: float = 0.0
    first_failure: str | None = None  # the problem and the start of the input
    failure_kinds: dict[str, int] = field(default_factory=dict)  # problem's first word -> count


def names_file(exc: Exception, path: Path) -> str | None:
    return None if str(exc).startswith(f"{path}: ") else f"message does not name the file: {exc}"


def one_short_line(exc: Exception, path: Path, limit: int = 260) -> str | None:
    """The file's error names it, on one line, and echoes no more than ``limit`` characters of the input."""
    text = str(exc)
    if "\n" in text or len(text) > len(str(path)) + limit:
        return f"message not one short line ({len(text)} characters)"
    return names_file(exc, path)


def all_finite(*arrays: Any) -> bool:
    return all(np.isfinite(a).all() for a in arrays)
