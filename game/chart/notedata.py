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

Charts as editors write them (ASCII, every row exactly ``columns`` wide, no keysound index) are read in a few
numpy passes over the whole text (:func:`_read_vectorised`); anything else, and any two lines that round to one
row, takes the line-by-line reader, which is the rule above written out. Both give the same notes (a test holds
the fast one to the other on random note data).
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

__all__ = ["ROWS_PER_BEAT", "NOTE_CHARS", "ReadNotes", "read_lines", "read_note_data"]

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


_ZERO, _TAIL, _KEYSOUND, _BRACKET = (ord(c) for c in "03K[")
_KNOWN = np.zeros(256, dtype=bool)
_KNOWN[[ord(c) for c in NOTE_CHARS]] = True
_HEAD = np.zeros(256, dtype=bool)
_HEAD[[ord(c) for c in HEADS]] = True


@dataclass
class ReadNotes:
    """The notes of a chart by row then column: row (1/48 beat), column, character (as its code point, ``code``;
    ``char`` as strings) and, for holds, the tail's row."""

    row: np.ndarray  # int64
    column: np.ndarray  # int8
    code: np.ndarray  # uint8: the note character's code point (every known character is ASCII)
    tail_row: np.ndarray  # int64; == row for notes without a tail
    adjusted: Counter[str] = field(default_factory=Counter)
    short_row: tuple[str, int] | None = None  # the first row with too few columns, and its measure (1-based)

    @property
    def char(self) -> list[str]:
        """The note characters, as strings."""
        return [chr(c) for c in self.code.tolist()]


def _rows(measure: np.ndarray, line: np.ndarray, lines: np.ndarray) -> np.ndarray:
    """StepMania's row of line ``line`` of ``lines`` in ``measure``: lrintf((m + l/n) * 4 * 48), in float32."""
    f32 = np.float32
    into = line.astype(f32) / lines.astype(f32)
    beat = (measure.astype(f32) + into) * f32(BEATS_PER_MEASURE)
    return np.rint(beat * f32(ROWS_PER_BEAT)).astype(np.int64)  # rint: ties to even, as lrintf


def read_note_data(text: str, columns: int) -> ReadNotes:
    """The notes of ``text`` (one player's note data) on ``columns`` panels, read as StepMania reads them."""
    if "//" in text:
        text = _COMMENT.sub("", text)
    fast = _read_vectorised(text, columns)
    return fast if fast is not None else read_lines(text, columns)


def _read_vectorised(text: str, columns: int) -> ReadNotes | None:
    """The notes of comment-free ``text`` when it is ASCII and every row is exactly ``columns`` wide with no
    keysound index; None for anything else (:func:`read_lines` reads it)."""
    if not text.isascii() or "[" in text:
        return None
    a = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
    comma = a == 44
    sep = comma | (a == 10)
    content = ~(sep | (a == 32) | (a == 9) | (a == 13))
    where = np.flatnonzero(content)
    if not len(where):
        empty = np.zeros(0, np.int64)
        return _result(empty, empty, empty, empty, Counter())
    segment = np.cumsum(sep)[where]  # which line (between two newlines or commas) each visible character is on
    begins = _starts(segment)
    first, last = where[begins], where[np.append(begins[1:], len(where)) - 1]
    if ((last - first + 1) != columns).any():
        return None  # a row wider or narrower than the chart, or one with a space inside
    # Measures: the texts between commas, an empty one is no measure; a row's line counts rows of its measure.
    commas_before = np.cumsum(comma)[first]
    bounds = np.concatenate(([-1], np.flatnonzero(comma), [len(a)]))
    measure_of_text = np.cumsum(np.diff(bounds) > 1) - 1
    measure = measure_of_text[commas_before]
    starts = _starts(commas_before)
    sizes = np.diff(np.append(starts, len(first)))
    line = np.arange(len(first)) - np.repeat(starts, sizes)
    lines = np.repeat(sizes, sizes)
    grid = a[first[:, None] + np.arange(columns)]
    filled = grid != _ZERO
    known = _KNOWN[grid]
    adjusted: Counter[str] = Counter()
    unknown = int((filled & ~known).sum())
    if unknown:
        adjusted[UNKNOWN] = unknown
    r, cols = np.nonzero(filled & known)
    rows = _rows(measure[r], line[r], lines[r])
    _count_snapped(line[r], lines[r], adjusted)
    codes = grid[r, cols]
    keys = rows * columns + cols
    if len(keys) > 1 and (np.diff(keys) <= 0).any():  # two lines on one row: the note-by-note placing
        return _result(*_pair_holds(rows, cols, [chr(c) for c in codes.tolist()], adjusted), adjusted)
    return _result(*_pair_unique(rows, cols.astype(np.int64), codes, adjusted), adjusted)


def _starts(values: np.ndarray) -> np.ndarray:
    """Where each run of equal values of a sorted array begins."""
    return np.flatnonzero(np.concatenate(([True], values[1:] != values[:-1])))


def _result(row: np.ndarray, col: np.ndarray, code: np.ndarray, tail: np.ndarray, adjusted: Counter[str],
            short_row: tuple[str, int] | None = None) -> ReadNotes:
    return ReadNotes(row.astype(np.int64), col.astype(np.int8), code.astype(np.uint8), tail.astype(np.int64),
                     adjusted=adjusted, short_row=short_row)


def _count_snapped(line: np.ndarray, lines: np.ndarray, adjusted: Counter[str]) -> None:
    """Count the notes off the 1/48-beat grid (a measure whose row count does not divide 192)."""
    snapped = int(((line * BEATS_PER_MEASURE * ROWS_PER_BEAT) % np.maximum(lines, 1) != 0).sum())
    if snapped:
        adjusted[SNAPPED] = snapped


def _pair_unique(rows: np.ndarray, cols: np.ndarray, codes: np.ndarray, adjusted: Counter[str]
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``_pair_holds`` for notes in (row, column) order of which no two share both (nothing is replaced), in
    numpy: each ``3`` ends the nearest earlier note of its column other than a keysound or a tail, if that note is
    a head and this is the first ``3`` to reach it."""
    if not len(rows):
        return rows, cols, codes, rows
    order = np.argsort(cols, kind="stable")  # by column, then row (the notes come by row)
    r, c, ch = rows[order], cols[order], codes[order]
    tail = ch == _TAIL
    index = np.arange(len(r))
    earlier = np.maximum.accumulate(np.where(~tail & (ch != _KEYSOUND), index, -1))
    ends = np.flatnonzero(tail)
    head = earlier[ends]
    ok = (head >= 0) & (c[np.maximum(head, 0)] == c[ends]) & _HEAD[ch[np.maximum(head, 0)]]
    reached, reaching = head[ok], ends[ok]  # both in order: the first tail to reach a head starts its run
    first = _starts(reached) if len(reached) else reached
    heads = reached[first]
    if len(ends) - len(heads):
        adjusted[LONE_TAILS] = len(ends) - len(heads)
    tail_row = r.copy()
    tail_row[heads] = r[reaching[first]]
    ended = np.zeros(len(r), dtype=bool)
    ended[heads] = True
    open_heads = _HEAD[ch] & ~ended
    if open_heads.any():
        adjusted[LONE_HEADS] = int(open_heads.sum())
    in_file = np.empty_like(tail_row)
    in_file[order] = tail_row  # back to (row, column) order
    keep = np.sort(order[~tail & ~open_heads])
    return rows[keep], cols[keep], codes[keep], in_file[keep]


def read_lines(text: str, columns: int) -> ReadNotes:
    """:func:`read_note_data` line by line, character by character, for comment-free ``text``: the rule as
    written in the module's doc."""
    adjusted: Counter[str] = Counter()
    short_row: tuple[str, int] | None = None
    where_m: list[int] = []
    where_l: list[int] = []
    where_n: list[int] = []
    cols: list[int] = []
    chars: list[str] = []
    measures = [m for m in text.split(",") if m]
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
    _count_snapped(l_a, n_a, adjusted)
    notes = _pair_holds(rows, np.array(cols, dtype=np.int64), chars, adjusted)
    return _result(*notes, adjusted, short_row)


def _pair_holds(rows: np.ndarray, cols: np.ndarray, chars: list[str], adjusted: Counter[str]
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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
    codes = np.array([ord(c) for c in out_char], dtype=np.int64)
    return (np.array(out_row, dtype=np.int64)[order], np.array(out_col, dtype=np.int8)[order],
            codes[order] if len(codes) else np.zeros(0, np.uint8), np.array(out_tail, dtype=np.int64)[order])


def _note_before(column: dict[int, list], row: int) -> int | None:
    """The row of the nearest note before ``row`` in a column, auto-keysounds skipped (rows were placed in
    increasing order, so the dict's order is the rows' order)."""
    for earlier in reversed(column):
        if earlier < row and column[earlier][0] != "K":
            return earlier
    return None
