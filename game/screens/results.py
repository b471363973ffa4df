"""Results: judgment counts, score, grade, max combo, the offset histogram and this play's offset proposal.

O applies the proposal: the audio offset moves by the play's mean offset (all players' hits), so a player
who hit 12 ms late on average is judged 12 ms later from the next song on; the settings are saved at once.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import pygame

from game.config import save_settings
from game.screens import ui
from game.screens.base import Frame
from game.screens.score_table import draw_score_table
from game.screens.timing_view import draw_histogram, draw_life_graph, early_late, histogram

if TYPE_CHECKING:
    from game.app import App
    from game.chart.song import Chart, Song
    from game.scores import ScoreEntry

# Report keys are StepMania's judgment names (game.play.session.REPORT_NAMES); counts are per note.
ROWS = (("W1", "Marvelous"), ("W2", "Perfect"), ("W3", "Great"), ("W4", "Good"), ("W5", "Boo"),
        ("Miss", "Miss"), ("Held", "Held"), ("LetGo", "Let Go"), ("HitMine", "Hit Mine"))
HISTOGRAM_SPAN_MS = 100.0  # the histogram shows +-100 ms (a Boo is 180)


class ResultsScreen:
    """Shows each player's report and the chart's score table (new entries highlighted).

    Enter or Escape returns to song select; R watches the replay of the new best entry.
    """

    def __init__(self, title: str, difficulty: str, reports: list[dict], song: Song | None = None,
                 chart: Chart | None = None, ranks: Sequence[int | None] = (), stage: str | None = None,
                 stage_dirs: Sequence[Path] = ()) -> None:
        self.title = title
        self.difficulty = difficulty
        self.reports = reports
        self.song, self.chart = song, chart
        self.ranks = list(ranks)  # each player's 1-based place in the table (None: not in it)
        self.stage, self.stage_dirs = stage, stage_dirs
        self.table: list[ScoreEntry] | None = None  # None: no table to show (no song given)
        self.app: App | None = None
        self.offset_note = ""  # what O did
        self.offset_applied = False

    @functools.cached_property
    def proposal_ms(self) -> float | None:
        """The play's mean offset over every player's timed hits (ms, + = late); None without hits."""
        offsets = [o for r in self.reports for o in r.get("offsets_ms", ())]
        return histogram(offsets, HISTOGRAM_SPAN_MS).mean_ms if offsets else None

    def apply_offset(self) -> None:
        """Move the audio offset by the play's mean offset (once) and save the settings."""
        app, mean = self.app, self.proposal_ms
        if app is None or mean is None or self.offset_applied:
            return
        settings = app.settings
        old = settings.audio_offset_ms
        settings.audio_offset_ms = round(max(-2000.0, min(2000.0, old + mean)), 1) + 0.0  # never -0.0
        self.offset_applied = True
        self.offset_note = (f"audio offset {old:+.1f} -> {settings.audio_offset_ms:+.1f} ms "
                            f"(this play was {early_late(mean)})")
        path = app.services.dirs.settings_file
        try:
            app.take_warnings(save_settings(settings, path))
        except OSError as exc:
            self.offset_note += f"; {path}: cannot save ({exc.strerror or exc}), it lasts until you quit"
        app.notify(self.offset_note)

    def on_enter(self, app: App) -> None:
        self.app = app
        if self.song is not None and self.chart is not None:
            self.table = app.scores.top(self.song, self.chart)

    def on_exit(self) -> None:
        pass

    def handle(self, event: object) -> None:
        if getattr(event, "type", None) != pygame.KEYDOWN or self.app is None:
            return
        if event.key in (pygame.K_RETURN, pygame.K_KP_ENTER, pygame.K_ESCAPE):
            self.app.pop()
        elif event.key == pygame.K_o:
            self.apply_offset()
        elif event.key == pygame.K_r and self.table:
            from game.screens.replays import watch_replay

            rank = next((r for r in self.ranks if r is not None), None)
            watch_replay(self.app, self.song, self.chart, self.table[(rank or 1) - 1], self.stage, self.stage_dirs)

    def update(self, now: float) -> None:
        pass

    def draw(self, frame: Frame) -> None:
        ui.clear(frame, ui.BACKGROUND)
        w, h = frame.width, frame.height
        text = frame.text
        text.draw(f"{self.title}  ({self.difficulty})", w / 2, h * 0.06, int(h * 0.05), ui.TEXT, anchor="center",
                  max_width=w * 0.96)
        columns = len(self.reports)
        share = 0.55 if self.table is not None else 1.0  # the score table takes the right of the screen
        for i, report in enumerate(self.reports):
            cx = w * share * (i + 0.5) / columns
            dx = w * min(0.12, 0.4 * share / columns)  # label to the left, count to the right
            column = w * share / columns * 0.94  # what each player's texts may span
            grade = "FAILED" if report["failed"] else report["grade"]
            text.draw(grade, cx, h * 0.2, int(h * 0.12), ui.grade_color(grade), anchor="center", max_width=column)
            text.draw(f"{report['score_percent']:.2f} %", cx, h * 0.31, int(h * 0.06), ui.TEXT, anchor="center",
                      max_width=column)
            y = h * 0.375
            size = int(h * 0.025)
            for key, label in ROWS:
                shown = text.draw(label, cx - dx, y, size, ui.judgment_color(key), anchor="midleft", max_width=dx)
                text.draw(str(report["judgments"][key]), cx + dx, y, size, ui.TEXT, anchor="midright",
                          max_width=2 * dx - shown[2] - size * 0.5)
                y += h * 0.031
            text.draw(f"max combo {report['max_combo']}", cx, y + h * 0.005, size, ui.TEXT, anchor="center",
                      max_width=column)
            box_w = min(column, w * 0.3)
            draw_life_graph(frame, report.get("life_graph", ()), cx - box_w / 2, y + h * 0.035, box_w, h * 0.06)
            hist = histogram(report.get("offsets_ms", ()), HISTOGRAM_SPAN_MS)
            draw_histogram(frame, hist, cx - box_w / 2, y + h * 0.115, box_w, h * 0.09)
            text.draw(f"mean {hist.mean_ms:+.1f}  median {hist.median_ms:+.1f}  sd {hist.std_ms:.1f} ms",
                      cx, y + h * 0.262, int(h * 0.026), ui.DIM, anchor="center", max_width=column)
        if self.table is not None:
            self._draw_table(frame)
        hint = "Enter continues   R watch the replay" if self.table else "Enter continues"
        mean = self.proposal_ms
        if self.offset_note:
            hint = self.offset_note
        elif mean is not None and abs(mean) >= 1.0:
            hint += f"   O: use this play's offset ({early_late(mean)})"
        text.draw(hint, w / 2, h * 0.95, int(h * 0.03), ui.DIM, anchor="center", max_width=w * 0.98)

    def _draw_table(self, frame: Frame) -> None:
        w, h = frame.width, frame.height
        marks = {r - 1: f"P{p + 1}" if len(self.reports) > 1 else "new" for p, r in enumerate(self.ranks)
                 if r is not None}
        frame.text.draw("High scores", w * 0.6, h * 0.16, int(h * 0.045), ui.TEXT)
        draw_score_table(frame, self.table, w * 0.6, h * 0.25, w * 0.37, h * 0.055, 10, marks)
