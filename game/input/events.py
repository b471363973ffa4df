"""Semantic input events: what every input source emits and the judge reads."""

from __future__ import annotations

from typing import NamedTuple, Protocol


class PanelEvent(NamedTuple):
    """A panel pressed or released by a player at song time ``t`` (seconds)."""

    player: int  # 0 or 1
    panel: int  # 0..3: left, down, up, right
    pressed: bool
    t: float


class InputSource(Protocol):
    """Anything that yields timestamped panel events.

    ``poll(now)`` returns, in time order, every event with ``t <= now`` that
    has not been returned before. Device sources stamp events with the song
    time at which they were read; scripted sources carry exact times.
    """

    def poll(self, now: float) -> list[PanelEvent]: ...
