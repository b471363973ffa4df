"""Writing charts into .ssc simfiles through the simfile library, for the generated songs and for autochart.

A chart to write has ``difficulty``, ``meter`` and ``notes``; each note has an exact ``beat`` and ``end_beat``
(fractions), a ``panel`` and a ``kind`` (tap, hold or mine).
"""

from __future__ import annotations

from collections.abc import Iterable
from fractions import Fraction
from typing import Any

from simfile.notes import Note, NoteData, NoteType
from simfile.ssc import SSCChart, SSCSimfile
from simfile.timing import Beat

from game.chart.notes import PANELS, NoteKind

PREVIEW_S = 12.0  # the song-select preview's length
_TYPES = {NoteKind.TAP: NoteType.TAP, NoteKind.HOLD: NoteType.HOLD_HEAD, NoteKind.MINE: NoteType.MINE}


def ssc_beat(beat: Fraction) -> Beat:
    """An exact beat as the simfile library's Beat."""
    return Beat(beat.numerator, beat.denominator)


def note_data(notes: Iterable[Any]) -> str:
    """The notes as .ssc note data (holds as head and tail), through the simfile library's serializer."""
    notes = list(notes)
    out = [Note(ssc_beat(n.beat), n.panel, _TYPES[n.kind]) for n in notes]
    out += [Note(ssc_beat(n.end_beat), n.panel, NoteType.TAIL) for n in notes if n.kind == NoteKind.HOLD]
    return str(NoteData.from_notes(sorted(out), PANELS))


def add_charts(sm: SSCSimfile, charts: Iterable[Any], credit: str, made_by: str) -> None:
    """Append one dance-single chart per entry, described as "<difficulty> (<made_by>)"."""
    for chart in charts:
        c = SSCChart.blank()
        c.stepstype = "dance-single"
        c.difficulty = chart.difficulty
        c.meter = str(chart.meter)
        c.description = f"{chart.difficulty} ({made_by})"
        c.credit = credit
        c.notes = note_data(chart.notes)
        sm.charts.append(c)
