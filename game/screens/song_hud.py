"""The song's part of the gameplay HUD: title and artist, the current BPM, the progress bar, Ready/Go, each
player's full-combo moment, the hold-to-quit prompt and the stage note. Read from the frame's snapshot.

Where it stands: with one player the track is on the left, so the song block is at the top right; with two it
sits at the top centre, between the tracks. A full combo is StepMania's: every tap and hold head W3 or better,
no hold let go; it is named by its worst judgment (Marvelous, Perfect, or plain).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from game.chart.notes import NoteKind
from game.play.windows import Judgment
from game.screens import ui
from game.screens.base import Frame

if TYPE_CHECKING:
    from game.chart.song import Chart, Song
    from game.play import PlayerSnapshot, PlaySnapshot
    from game.screens.track_view import TrackLayout

READY_S = 1.6  # "Ready" until this long before the first note, then "Go!" until GO_END_S before it
GO_END_S = 0.4
FULL_COMBO_SHOW_S = 3.0
BPM_FLASH_S = 1.0
HOLD_LABELS = {"quit": "keep holding Esc to quit (no score)", "give_up": "keep holding Enter to give up"}
_FC_NAMES = {Judgment.W1: ("Marvelous Full Combo", (0.6, 0.95, 1.0, 1.0)),
             Judgment.W2: ("Perfect Full Combo", (1.0, 0.9, 0.3, 1.0)),
             Judgment.W3: ("Full Combo", (0.4, 1.0, 0.5, 1.0))}


def judged_notes(kinds: np.ndarray) -> np.ndarray:
    """Which notes a full combo counts: every tap, hold and roll head and lift (not mines, not fakes)."""
    return (kinds != NoteKind.MINE) & (kinds != NoteKind.FAKE)


def full_combo(play: PlayerSnapshot, mask: np.ndarray | None = None) -> Judgment | None:
    """The full combo's level once every tap and hold head is judged (its worst judgment), else None;
    ``mask``: ``judged_notes`` of the chart, when the caller keeps it."""
    if mask is None:
        mask = judged_notes(play.notes.kind)
    judged = play.judgment[mask]
    if not judged.size or (judged == 0).any():
        return None
    worst = int(judged.max())
    if worst > Judgment.W3 or (play.hold_outcome[mask] == Judgment.HOLD_NG).any():
        return None
    return Judgment(worst)


def bpm_text(bpm: float) -> str:
    """"150" for a whole BPM, "128.5" otherwise."""
    return f"{bpm:.0f}" if abs(bpm - round(bpm)) < 0.05 else f"{bpm:.1f}"


class SongHud:
    """Draws the song's HUD; keeps only what it needs to animate (the BPM shown, when a full combo came)."""

    def __init__(self, song: Song, charts: Sequence[Chart]) -> None:
        self.song, self.charts = song, list(charts)
        firsts = [float(c.notes.time[0]) for c in self.charts if len(c.notes)]
        self.first_note = min(firsts) if firsts else None
        self._bpm_shown: str | None = None
        self._bpm_changed = -np.inf
        self._combo_seen: list[tuple[float, Judgment] | None] = [None] * len(self.charts)  # (when, level)
        self._counted = [judged_notes(c.notes.kind) for c in self.charts]  # made once, read every frame
        self.stage_note = ""  # set when the stage was swapped for a faster one

    def draw(self, frame: Frame, snapshot: PlaySnapshot, t: float, progress: float,
             layouts: Sequence[TrackLayout], hold: str = "", hold_done: float = 0.0) -> None:
        """The HUD at song time ``t``; ``hold`` ("quit", "give_up" or "") is a button held down, ``hold_done`` in
        [0, 1] how far it has got."""
        self._song_block(frame, t, progress, len(self.charts))
        self._ready_go(frame, t)
        for p, (play, lay) in enumerate(zip(snapshot.players, layouts, strict=True)):
            self._full_combo(frame, p, play, lay, t)
        h = frame.height
        if hold:
            w = frame.width * 0.3
            x, y = (frame.width - w) / 2, h * 0.8
            label = HOLD_LABELS[hold]
            frame.text.draw(label, frame.width / 2, y - h * 0.045, int(h * 0.035), ui.TEXT, anchor="midtop", outline=2)
            ui.rect(frame, x, y, w, h * 0.012, (0.1, 0.1, 0.16, 0.8), radius=0.0)
            ui.rect(frame, x, y, w * min(1.0, hold_done), h * 0.012, ui.WARN, radius=0.0)
        if self.stage_note:
            frame.text.draw(self.stage_note, frame.width - 8, h - 6, max(9, int(h * 0.024)), ui.DIM,
                            anchor="bottomright", max_width=frame.width * 0.5, outline=1)

    def _song_block(self, frame: Frame, t: float, progress: float, players: int) -> None:
        w, h = frame.width, frame.height
        width = w * (0.26 if players > 1 else 0.3)
        x = w / 2 - width / 2 if players > 1 else w * 0.98 - width
        y = h * 0.025
        text, song = frame.text, self.song
        text.draw(song.title, x, y, int(h * 0.036), ui.TEXT, max_width=width, outline=2)
        text.draw(song.artist, x, y + h * 0.045, int(h * 0.027), ui.DIM, max_width=width, outline=1)
        chart = self.charts[0]
        bpm = bpm_text(float(chart.timing.bpm_at(chart.timing.beat_at(t))))
        if bpm != self._bpm_shown:
            if self._bpm_shown is not None:
                self._bpm_changed = t
            self._bpm_shown = bpm
        flash = 0.0 <= t - self._bpm_changed < BPM_FLASH_S
        text.draw(f"BPM {bpm}", x + width, y + h * 0.045, int(h * (0.034 if flash else 0.028)),
                  ui.ACCENT if flash else ui.TEXT, anchor="topright", outline=1)
        bar_y, bar_h = y + h * 0.085, max(5.0, h * 0.012)
        ui.rect(frame, x, bar_y, width, bar_h, (0.1, 0.1, 0.16, 0.85), radius=0.0)
        ui.rect(frame, x, bar_y, width * min(1.0, max(0.0, progress)), bar_h, ui.ACCENT, radius=0.0)

    def _ready_go(self, frame: Frame, t: float) -> None:
        if self.first_note is None or t >= self.first_note - GO_END_S:
            return
        word = "Ready" if t < self.first_note - READY_S else "Go!"
        frame.text.draw(word, frame.width / 2, frame.height * 0.42, int(frame.height * 0.11), ui.ACCENT,
                        anchor="center", outline=3)

    def _full_combo(self, frame: Frame, p: int, play: PlayerSnapshot, lay: TrackLayout, t: float) -> None:
        if self._combo_seen[p] is None:
            level = full_combo(play, self._counted[p])
            if level is None:
                return
            self._combo_seen[p] = (t, level)
        when, level = self._combo_seen[p]
        age = t - when
        if not 0.0 <= age < FULL_COMBO_SHOW_S:
            return
        name, color = _FC_NAMES[level]
        alpha = min(1.0, (FULL_COMBO_SHOW_S - age) * 2.0)
        cx = lay.left + lay.width / 2
        frame.text.draw(name, cx, frame.height * 0.66, int(frame.height * 0.05), (*color[:3], alpha),
                        anchor="center", max_width=lay.width * 1.4, outline=3)
