"""A chart's high-score table drawn on a screen (song select and results share it)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from game.screens import ui
from game.screens.base import Frame

if TYPE_CHECKING:
    from game.scores import ScoreEntry

JUDGMENT_KEYS = ("W1", "W2", "W3", "W4", "W5", "Miss")


def judgments_text(entry: ScoreEntry) -> str:
    """ "W1/W2/W3/W4/W5/Miss" counts, e.g. "120/8/2/0/0/1"."""
    return "/".join(str(entry.judgments.get(k, 0)) for k in JUDGMENT_KEYS)


def draw_score_table(frame: Frame, entries: Sequence[ScoreEntry], x: float, y: float, width: float,
                     row_h: float, rows: int, marks: dict[int, str] | None = None, judgments: bool = True) -> None:
    """``entries`` best first from (x, y): rank, grade, percent, judgments and date; rows in ``marks``
    (0-based rank -> label such as "P1") are highlighted and labelled."""
    text = frame.text
    size = max(8, int(row_h * 0.7))
    marks = marks or {}
    if not entries:
        text.draw("no scores yet", x, y, size, ui.DIM, max_width=width)
        return
    for i, entry in enumerate(entries[:rows]):
        top = y + i * row_h
        if i in marks:
            ui.rect(frame, x - width * 0.02, top - row_h * 0.1, width * 1.04, row_h, ui.HIGHLIGHT, radius=2.0)
            text.draw(marks[i], x - width * 0.04, top, size, ui.ACCENT, anchor="topright")
        color = ui.TEXT if i in marks or not marks else ui.DIM
        # right-aligned cells first: the cell left of each gets the room they leave
        gap = size * 0.5
        text.draw(f"{i + 1}.", x, top, size, color, max_width=width * 0.09 - gap)
        percent = text.draw(f"{entry.percent:.2f}%", x + width * 0.42, top, size, color, anchor="topright",
                            max_width=width * 0.2)
        text.draw(entry.grade, x + width * 0.09, top, size, ui.grade_color(entry.grade),
                  max_width=width * 0.33 - percent[2] - gap)
        date = text.draw(entry.date[:10], x + width, top, size, color, anchor="topright",
                         max_width=width * (0.3 if judgments else 0.54))
        if judgments:
            text.draw(judgments_text(entry), x + width * 0.46, top, size, color,
                      max_width=width * 0.54 - date[2] - gap)
