"""Read one chart's note data the way StepMania 5 does (``NoteDataUtil::LoadFromSMNoteDataString``).

* Measures are split on ``,`` (an empty text between two commas is no measure), lines on newlines; each line is
  trimmed and a blank line is no row.
* Line ``l`` of the ``n`` lines of measure ``m`` lies at beat ``4 (m + l / n)``, rounded to StepMania's grid of
  48 rows a beat (``ROWS_PER_BEAT``), computed in float32 as StepMania computes it: a 7-row measure's notes move
  to the nearest 1/48 beat.
* A line's first ``columns`` note characters are read (a ``[n]`` keysound index after one is skipped); the rest
  of a wider line is ignored. A shorter line is reported (``short_row``): the loader refuses it as cut off.
* An unknown character is an empty column.
* A ``3`` ends the hold whose head is the nearest earlier note in its column (auto-keysounds do not count); any
  other note there, or none, leaves the ``3`` unmatched and ignored. A head no tail ends is removed.
* A later note on the same row and column replaces the earlier one (two lines that round to one row).

Everything StepMania adjusts is counted in :attr:`ReadNotes.adjusted`, so the loader can say what it changed.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

__all__ = ["ROWS_PER_BEAT", "NOTE_CHARS", "ReadNotes", "read_note_data"]

ROWS_PER_BEAT = 48  # StepMania's NoteTypes.h: the grid every note row is rounded to
BEATS_PER_MEASURE = 4
NOTE_CHARS = frozenset("124MKLF3")  # what StepMania's reader knows; '0' is empty, anything else is unknown
HEADS = frozenset("24")
_COMMENT = re.compile(r"//[^\n]*")
_EMPTY_ROW = re.compile(r"0+")

# Keys of ReadNotes.adjusted: what StepMania changes about a chart as it reads it.
WIDE_ROWS = "wide rows"
UNKNOWN = "unknown characters"
SNAPPED = "notes snapped"
LONE_HEADS = "lone heads"
LONE_TAILS = "lone tails"
REPLACED = "notes replaced"


@dataclass
class ReadNotes:
    """The notes of a chart in file order: row (1/48 beat), column, character and, for holds, the tail's row."""

    row: np.ndarray  # int64
    column: np.ndarray  # int8
    char: list[str]
    tail_row: np.ndarray  # int64; == row for notes without a tail
    adjusted: Counter[str] = field(default_factory=Counter)
    short_row: tuple[str, int] | None = None  # the first row with too few columns, and its measure (1-based)


def _rows(measure: np.ndarray, line: np.ndarray, lines: np.ndarray) -> np.ndarray:
    """StepMania's row of line ``line`` of ``lines`` in ``measure``: lrintf((m + l/n) * 4 * 48), in float32."""
    f32 = np.float32
    into = line.astype(f32) / lines.astype(f32)
    beat = (measure.astype(f32) + into) * f32(BEATS_PER_MEASURE)
    return np.rint(beat * f32(ROWS_PER_BEAT)).astype(np.int64)  # rint: ties to even, as lrintf


def read_note_data(text: str, columns: int) -> ReadNotes:
    """The notes of ``text`` (one player's note data) on ``columns`` panels, read as StepMania reads them."""
    adjusted: Counter[str] = Counter()
    short_row: tuple[str, int] | None = None
    where_m: list[int] = []
    where_l: list[int] = []
    where_n: list[int] = []
    cols: list[int] = []
    chars: list[str] = []
    measures = [m for m in _COMMENT.sub("", text).split(",") if m]
    for m, measure in enumerate(measures):
        lines = [s for s in (raw.strip(" \t\r\n") for raw in measure.split("\n")) if s]
        n = len(lines)
        for li, line in enumerate(lines):
            if len(line) == columns and _EMPTY_ROW.fullmatch(line):
                continue  # the common empty row
            track, p, end = 0, 0, len(line)
            while track < columns and p < end:
                ch = line[p]
                p += 1
                if p < end and line[p] == "[":  # a keysound index: skip past its ']'
                    close = line.find("]", p)
                    p = end if close < 0 else close + 1
                if ch != "0":
                    if ch in NOTE_CHARS:
                        where_m.append(m)
                        where_l.append(li)
                        where_n.append(n)
                        cols.append(track)
                        chars.append(ch)
                    else:
                        adjusted[UNKNOWN] += 1
                track += 1
            if p < end:
                adjusted[WIDE_ROWS] += 1
            elif track < columns and short_row is None:
                short_row = (line, m + 1)
    m_a, l_a, n_a = (np.array(v, dtype=np.int64) for v in (where_m, where_l, where_n))
    rows = _rows(m_a, l_a, n_a)
    off_grid = (l_a * BEATS_PER_MEASURE * ROWS_PER_BEAT) % np.maximum(n_a, 1) != 0
    snapped = int(off_grid.sum())
    if snapped:
        adjusted[SNAPPED] = snapped
    notes = _pair_holds(rows, np.array(cols, dtype=np.int64), chars, adjusted)
    return ReadNotes(*notes, adjusted=adjusted, short_row=short_row)


def _pair_holds(rows: np.ndarray, cols: np.ndarray, chars: list[str], adjusted: Counter[str]
                ) -> tuple[np.ndarray, np.ndarray, list[str], np.ndarray]:
    """Place the notes column by column as StepMania's NoteData does: replace on one row, end holds at their
    ``3`` (``NoteData::IsHoldNoteAtRow``), drop the heads left open."""
    placed: list[dict[int, list]] = [{} for _ in range(int(cols.max()) + 1 if len(cols) else 0)]
    for row, col, ch in zip(rows.tolist(), cols.tolist(), chars, strict=True):
        column = placed[col]
        if ch != "3":
            if row in column:
                adjusted[REPLACED] += 1
            column[row] = [ch, row if ch not in HEADS else None]  # None: a head waiting for its tail
            continue
        head = _note_before(column, row)
        if head is not None and column[head][0] in HEADS and column[head][1] is None:
            column[head][1] = row
        else:
            adjusted[LONE_TAILS] += 1
    out_row: list[int] = []
    out_col: list[int] = []
    out_char: list[str] = []
    out_tail: list[int] = []
    for col, column in enumerate(placed):
        for row, (ch, tail) in column.items():
            if tail is None:
                adjusted[LONE_HEADS] += 1
                continue
            out_row.append(row)
            out_col.append(col)
            out_char.append(ch)
            out_tail.append(tail)
    order = np.lexsort((np.array(out_col, dtype=np.int64), np.array(out_row, dtype=np.int64)))
    return (np.array(out_row, dtype=np.int64)[order], np.array(out_col, dtype=np.int8)[order],
            [out_char[i] for i in order.tolist()], np.array(out_tail, dtype=np.int64)[order])


def _note_before(column: dict[int, list], row: int) -> int | None:
    """The row of the nearest note before ``row`` in a column, auto-keysounds skipped (rows were placed in
    increasing order, so the dict's order is the rows' order)."""
    for earlier in reversed(column):
        if earlier < row and column[earlier][0] != "K":
            return earlier
    return None
