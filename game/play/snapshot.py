"""What the views read of a play: one immutable snapshot per frame, made by ``PlaySession.snapshot(t)``.

The track, the HUD, the dancer and the results read this and nothing of the judges. It is cheap to make:
the per-note arrays are read-only views of the judge's own (made once per session, shared by every
snapshot), so a snapshot copies no chart. They therefore show the judge's state as it is when read: a
snapshot is for the frame it was made for (copy an array to keep it longer).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from game.chart.notes import PANELS, NoteTrack
from game.play.judge import HoldState
from game.play.windows import Judgment


class PlayerSnapshot(NamedTuple):
    """One player's play at song time ``t``: the notes with their state, live holds, panels, HUD figures."""

    notes: NoteTrack  # the chart's notes (read-only arrays)
    judgment: np.ndarray  # int8 per note: its ``Judgment`` value, 0 = not judged yet
    hidden: np.ndarray  # bool per note: no longer drawn (hit well, finished, or a mine gone off)
    hold_outcome: np.ndarray  # int8 per note: HOLD_OK / HOLD_NG once a hold or roll is decided, else 0
    holds: tuple[HoldState, ...]  # holds and rolls alive at ``t``, with their life then
    pressed: tuple[bool, ...]  # which panels are down
    life: float
    combo: int
    score_percent: float
    last_judgment: Judgment | None
    last_judgment_t: float | None
    last_offset: float | None  # seconds, + = late; None unless the last judgment was a timed hit
    failed: bool


class PlaySnapshot(NamedTuple):
    """Every player's play at song time ``t``."""

    t: float
    players: tuple[PlayerSnapshot, ...]

    @property
    def pressed(self) -> tuple[bool, ...]:
        """The panels any player holds down (they light on the stage's dance mat)."""
        return tuple(any(p.pressed[panel] for p in self.players) for panel in range(PANELS))


def read_only(array: np.ndarray) -> np.ndarray:
    """A view of ``array`` that cannot be written through (the array itself stays writable)."""
    view = array.view()
    view.flags.writeable = False
    return view


def read_only_track(notes: NoteTrack) -> NoteTrack:
    """``notes`` with every array a read-only view (no copy)."""
    return NoteTrack(*(read_only(getattr(notes, name)) for name in NoteTrack.__dataclass_fields__))
