"""Small hand-written note tracks for the GL-free judging, scoring, session and input tests."""

from __future__ import annotations

import numpy as np

from game.chart.notes import NoteKind, NoteTrack

TAP, HOLD, ROLL, MINE, LIFT, FAKE = (NoteKind.TAP, NoteKind.HOLD, NoteKind.ROLL, NoteKind.MINE,
                                     NoteKind.LIFT, NoteKind.FAKE)


def track(*notes: tuple) -> NoteTrack:
    """A NoteTrack from (time, panel, kind[, end_time]) tuples; notes at one time share a row (2 beats/s)."""
    notes = tuple(sorted(notes, key=lambda n: (n[0], n[1])))
    time = np.array([n[0] for n in notes], dtype=np.float64)
    end = np.array([n[3] if len(n) > 3 else n[0] for n in notes], dtype=np.float64)
    row = np.unique(time, return_inverse=True)[1].astype(np.int32)
    return NoteTrack(time, time * 2, end, end * 2, np.array([n[1] for n in notes], dtype=np.int8),
                     np.array([int(n[2]) for n in notes], dtype=np.int8), row)
