"""Sync calibration: the click track plays, the player taps any panel key on each click, the game proposes.

Each tap is stamped with the song clock by the one input rule (``game.clock.input_time``; the clock already
includes the current audio offset), so the mean tap error is the change the offset needs. The click
track's song time is its clock's, read once a frame in ``update``. The proposal (game.play.sync_offset) is
shown live; Enter accepts it once it is steady enough, Escape leaves the offset as it was.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pygame

from game.clock import input_time
from game.config import key_bindings
from game.content.sync_song import CALIBRATION_FILE, CALIBRATION_TRACK
from game.play.sync_offset import BeatTrack, Proposal, propose_offset, tap_errors_ms
from game.screens import ui
from game.screens.base import Frame

if TYPE_CHECKING:
    from pathlib import Path

    from game.app import App
    from game.clock import Clock

PLOT_MS = 100.0  # the tap plot spans +-this
MAX_OFFSET_MS = 2000.0


class CalibrationScreen:
    """Plays the click track once; Enter accepts a steady proposal, Escape rejects it."""

    def __init__(self, clock: Clock | None = None, track: BeatTrack = CALIBRATION_TRACK,
                 music_file: Path = CALIBRATION_FILE) -> None:
        self.track = track
        self.music_file = music_file
        self.clock = clock
        self.app: App | None = None
        self.taps: list[float] = []
        self.errors = np.zeros(0)  # each tap's error, ms (made once per tap, not per frame)
        self.t = 0.0
        self.finished = False
        self.proposal = propose_offset(self.errors)
        self.silent = False  # no sound device: the clicks cannot be heard
        self._beats = track.beats()

    def on_enter(self, app: App) -> None:
        self.app = app
        if self.clock is None:
            self.clock = self._audio_clock(app)
        self.clock.start(0.0)

    def _audio_clock(self, app: App) -> Clock:
        """The music's clock with the current offset; a missing or broken file means a silent, timed run."""
        from game.audio.music import MusicPlayer, apply_volume

        music = app.music if app.music is not None else MusicPlayer(None, 44100, 1024, "no music player")
        self.silent = not music.available
        if music.available:
            try:
                music.load(self.music_file)
            except Exception as exc:  # noqa: BLE001 - any decoder error: the taps still count, say why
                app.notify(f"{self.music_file}: cannot play the calibration song ({exc})")
            apply_volume(music, app.settings.volume)
        return app.services.song_clock(music.for_song(self.music_file), app.settings.audio_offset_ms)

    def on_exit(self) -> None:
        if self.clock is not None:
            self.clock.stop()

    def handle(self, event: object) -> None:
        if getattr(event, "type", None) != pygame.KEYDOWN or self.app is None:
            return
        if event.key == pygame.K_ESCAPE:
            self.app.pop()
        elif event.key in (pygame.K_RETURN, pygame.K_KP_ENTER) and self.proposal.accepted:
            self.accept()
        elif key_bindings(self.app.settings).lookup(event.key) is not None and not self.finished:
            self.tap(input_time(self.clock, event))

    def tap(self, t: float) -> None:
        """A tap at song time ``t``: the proposal follows every tap."""
        self.taps.append(t)
        self.errors = tap_errors_ms(self.taps, self._beats)
        self.proposal = propose_offset(self.errors)

    def accept(self) -> None:
        """Set the audio offset the proposal asks for and leave."""
        settings = self.app.settings
        old = settings.audio_offset_ms
        new = round(min(MAX_OFFSET_MS, max(-MAX_OFFSET_MS, old + self.proposal.change_ms)), 1) + 0.0  # never -0.0
        settings.audio_offset_ms = new
        self.app.notify(f"audio offset {old:+.1f} ms -> {new:+.1f} ms")
        self.app.pop()

    def update(self, now: float) -> None:
        """Read the click track's clock (``now`` is the app's UI time, not song time)."""
        if self.finished:
            return
        self.t = self.clock.now()
        if self.t >= self.track.length_s:
            self.finished = True
            self.clock.stop()

    def draw(self, frame: Frame) -> None:
        ui.clear(frame, ui.BACKGROUND)
        w, h = frame.width, frame.height
        text = frame.text
        text.draw("Sync calibration", w / 2, h * 0.06, int(h * 0.06), ui.TEXT, anchor="center")
        text.draw("Tap any panel key on every click", w / 2, h * 0.15, int(h * 0.04), ui.DIM, anchor="center")
        progress = min(1.0, max(0.0, self.t / self.track.length_s))
        ui.rect(frame, w * 0.1, h * 0.22, w * 0.8, h * 0.02, (0.15, 0.15, 0.2, 1.0), radius=2.0)
        ui.rect(frame, w * 0.1, h * 0.22, w * 0.8 * progress, h * 0.02, ui.DIM, radius=2.0)
        self._draw_plot(frame, h * 0.42)
        p = self.proposal
        text.draw(f"{len(self.taps)} taps   {p.reason}", w / 2, h * 0.62, max(9, int(h * 0.035)),
                  ui.TEXT, anchor="center", max_width=w * 0.96)
        self._draw_verdict(frame, p)

    def _draw_plot(self, frame: Frame, cy: float) -> None:
        """Each tap's error as a dot on a +-100 ms line (late to the right); the mean as a bar."""
        w, h = frame.width, frame.height
        left, span = w * 0.1, w * 0.8
        ui.rect(frame, left, cy - 1, span, 2, ui.DIM, radius=0.0)
        ui.rect(frame, left + span / 2 - 1, cy - h * 0.06, 2, h * 0.12, ui.DIM, radius=0.0)
        frame.text.draw(f"-{PLOT_MS:.0f} ms", left, cy + h * 0.07, max(8, int(h * 0.03)), ui.DIM)
        frame.text.draw(f"+{PLOT_MS:.0f} ms", left + span, cy + h * 0.07, max(8, int(h * 0.03)), ui.DIM,
                        anchor="topright")
        xs = left + span * (0.5 + np.clip(self.errors, -PLOT_MS, PLOT_MS) / (2 * PLOT_MS))
        ui.dots(frame, xs, cy, max(3.0, h * 0.02), ui.PANEL_COLORS[1])
        if self.proposal.used:
            x = left + span * (0.5 + np.clip(self.proposal.mean_ms, -PLOT_MS, PLOT_MS) / (2 * PLOT_MS))
            ui.rect(frame, x - 1.5, cy - h * 0.05, 3, h * 0.1, ui.ACCENT, radius=0.0)

    def _draw_verdict(self, frame: Frame, p: Proposal) -> None:
        w, h = frame.width, frame.height
        old = self.app.settings.audio_offset_ms if self.app else 0.0
        if p.accepted:
            line, color = f"offset {old:+.1f} ms -> {old + p.change_ms:+.1f} ms: Enter accepts, Esc rejects", ui.ACCENT
        elif self.finished:
            line, color = "not steady enough to propose an offset: Esc goes back", ui.WARN
        else:
            line, color = f"current offset {old:+.1f} ms   Esc goes back", ui.DIM
        frame.text.draw(line, w / 2, h * 0.74, max(9, int(h * 0.035)), color, anchor="center", max_width=w * 0.96)
        if self.silent:
            frame.text.draw("no sound device: the clicks cannot be heard", w / 2, h * 0.84,
                            max(9, int(h * 0.03)), ui.WARN, anchor="center")
