"""GL-free note data: note kinds and a chart's notes as float64 numpy arrays.

Every note is converted to seconds once, when the chart loads; gameplay only
indexes these arrays and never walks the timing again.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from game.chart.pads import DANCE_SINGLE

PANELS = DANCE_SINGLE.count  # the game's pad layout (game.chart.pads): left, down, up, right
PANEL_NAMES = DANCE_SINGLE.names


class NoteKind(IntEnum):
    """What a note asks of the player."""

    TAP = 1
    HOLD = 2  # press at time, keep down until end_time
    ROLL = 3  # press at time, re-tap at least every roll window until end_time
    MINE = 4  # do not have the panel down as it passes
    LIFT = 5  # release at time (judged like a tap on release)
    FAKE = 6  # shown, never judged


@dataclass(frozen=True)
class NoteTrack:
    """A chart's notes, sorted by (time, panel). All arrays share one length.

    ``time``/``end_time`` are song seconds (float64), ``beat``/``end_beat`` the
    chart's beats; for notes without a tail ``end_* == start``. ``row`` groups
    notes that share a beat (jumps): same row index, same time.
    """

    time: np.ndarray
    beat: np.ndarray
    end_time: np.ndarray
    end_beat: np.ndarray
    panel: np.ndarray  # int8, 0..PANELS-1
    kind: np.ndarray  # int8, NoteKind values
    row: np.ndarray  # int32

    def __len__(self) -> int:
        return int(self.time.shape[0])

    @staticmethod
    def empty() -> NoteTrack:
        f = np.zeros(0, dtype=np.float64)
        return NoteTrack(f, f, f, f, np.zeros(0, np.int8), np.zeros(0, np.int8), np.zeros(0, np.int32))

    def mask(self, *kinds: NoteKind) -> np.ndarray:
        """Boolean mask of the notes whose kind is one of ``kinds``."""
        return np.isin(self.kind, [int(k) for k in kinds])

    def judged_count(self) -> int:
        """Notes that score a tap judgment (taps, holds, rolls and lifts)."""
        return int(self.mask(NoteKind.TAP, NoteKind.HOLD, NoteKind.ROLL, NoteKind.LIFT).sum())


def notes_digest(track: NoteTrack) -> str:
    """Hex SHA-1 of a chart's notes (times, beats, panels, kinds): it changes whenever the steps change."""
    h = hashlib.sha1()
    for array, dtype in ((track.time, np.float64), (track.end_time, np.float64), (track.beat, np.float64),
                         (track.end_beat, np.float64), (track.panel, np.int8), (track.kind, np.int8)):
        h.update(np.ascontiguousarray(array, dtype).tobytes())
    return h.hexdigest()


NOTE_COUNT_FIELDS = ("notes", "steps", "jumps", "holds", "rolls", "mines", "lifts", "fakes")
_JUDGED = np.zeros(8, dtype=bool)
_JUDGED[[NoteKind.TAP, NoteKind.HOLD, NoteKind.ROLL, NoteKind.LIFT]] = True


@dataclass(frozen=True)
class NoteCounts:
    """What the song wheel says of a chart: its notes, those judged (``steps``), rows of two or more judged
    notes (``jumps``), and the notes of each other kind."""

    notes: int
    steps: int
    jumps: int
    holds: int
    rolls: int
    mines: int
    lifts: int
    fakes: int

    @staticmethod
    def of(track: NoteTrack) -> NoteCounts:
        per_kind = np.bincount(track.kind.astype(np.int64), minlength=8) if len(track) else np.zeros(8, np.int64)
        judged = _JUDGED[track.kind]
        rows = np.bincount(track.row[judged]) if judged.any() else np.zeros(0, np.int64)
        return NoteCounts(len(track), int(judged.sum()), int((rows >= 2).sum()), int(per_kind[NoteKind.HOLD]),
                          int(per_kind[NoteKind.ROLL]), int(per_kind[NoteKind.MINE]), int(per_kind[NoteKind.LIFT]),
                          int(per_kind[NoteKind.FAKE]))
