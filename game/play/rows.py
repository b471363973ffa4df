"""The row rule: one judgment for a row of notes (a jump), as StepMania gives it.

StepMania judges a row once all its notes are judged, by ``NoteDataWithScoring::LastTapNoteWithResult``:
a Miss anywhere makes the row a Miss; otherwise the row takes the judgment of the note hit latest relative
to its own time (the largest offset), a tie going to the later panel. Dance points, life, the combo and
StepMania's judgment counts all follow that one judgment (``docs/RULES.md``, rule 3).
"""

from __future__ import annotations

from collections.abc import Iterable

from game.play.windows import Judgment


def row_judgment(notes: Iterable[tuple[int, Judgment, float | None]]) -> tuple[Judgment, float | None]:
    """The judgment of a completely judged row, and its note's offset, from its notes'
    ``(panel, judgment, offset)``."""
    best: tuple[float, int] | None = None
    result: tuple[Judgment, float | None] = (Judgment.MISS, None)
    for panel, judgment, offset in notes:
        if judgment == Judgment.MISS:
            return Judgment.MISS, None
        key = (0.0 if offset is None else offset, panel)
        if best is None or key >= best:
            best, result = key, (judgment, offset)
    return result
