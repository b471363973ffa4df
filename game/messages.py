"""Text from a user's file, echoed in a message (a BROKEN line, a warning, an error), cut to a sane length.

A 10 MB note row or a 5,000-digit number must not flood the console or the song list: values are quoted
and cut to a few dozen characters, whole messages to one line of :data:`MESSAGE_LIMIT` characters.
"""

from __future__ import annotations

__all__ = ["MESSAGE_LIMIT", "cut", "quoted"]

MESSAGE_LIMIT = 200


def quoted(text: object, limit: int = 40) -> str:
    """``repr(text)`` cut to about ``limit`` characters (``'abc...'``), for values echoed in messages."""
    shown = repr(text)
    return shown if len(shown) <= limit else f"{shown[:limit - 4]}...{shown[-1]}"


def cut(message: str, limit: int = MESSAGE_LIMIT) -> str:
    """``message`` on one line (runs of whitespace made one space), cut to ``limit`` characters."""
    message = " ".join(message.split())
    return message if len(message) <= limit else f"{message[:limit - 3]}..."
