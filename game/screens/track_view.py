"""Draws the arrow track of each player: receptors, arrows, holds, mines and the HUD around them.

Arrows scroll as StepMania scrolls them (``game.chart.scroll``): each player's speed mod (XMod, CMod, MMod) and the
chart's #SCROLLS and #SPEEDS, at StepMania's scale of 64 pixels a beat at 1x on a 480-pixel-high screen, scaled to
this one. Positions are computed with numpy for the notes near the receptors only, then drawn with one instanced
Batch2D call per layer. The play's state comes from the frame's ``PlaySnapshot`` alone (never from a judge).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from game.chart.notes import PANELS, NoteKind
from game.chart.pads import DANCE_SINGLE
from game.chart.scroll import ArrowScroller, SpeedMod, pixels_per_spacing, read_bpm
from game.play.windows import Judgment, TimingWindows
from game.render.batch2d import PANEL_ROTATIONS, Shape, pack_instances
from game.screens import ui
from game.screens.base import Frame
from game.screens.timing_view import ErrorBar

if TYPE_CHECKING:
    from game.chart.song import Chart
    from game.play import PlayerSnapshot, PlaySnapshot

# Arrow colour by rhythmic quantisation (StepMania's note colours): 4th, 8th, 12th, 16th, 24th, 32nd, other.
QUANT_DIVISIONS = (1, 2, 3, 4, 6, 8)
QUANT_COLORS = np.array([
    (1.0, 0.25, 0.25, 1.0), (0.25, 0.45, 1.0, 1.0), (0.75, 0.3, 1.0, 1.0), (1.0, 0.9, 0.2, 1.0),
    (1.0, 0.4, 0.8, 1.0), (1.0, 0.6, 0.2, 1.0), (0.3, 1.0, 0.8, 1.0),
], dtype=np.float32)
JUDGMENT_NAMES = {Judgment.W1: ("Marvelous", "W1"), Judgment.W2: ("Perfect", "W2"), Judgment.W3: ("Great", "W3"),
                  Judgment.W4: ("Good", "W4"), Judgment.W5: ("Boo", "W5"), Judgment.MISS: ("Miss", "Miss"),
                  Judgment.HOLD_OK: ("OK", "Held"), Judgment.HOLD_NG: ("NG", "LetGo"),
                  Judgment.MINE_HIT: ("Mine!", "HitMine"), Judgment.HOLD_MISSED: ("NG", "MissedHold")}
JUDGMENT_SHOW_S = 0.8
LANE_BACKDROP = (0.0, 0.0, 0.0, 0.55)  # darkens the stage behind the arrows so they stay readable


def quant_colors(beats: np.ndarray) -> np.ndarray:
    """The colour of each note from where its beat falls in the measure."""
    index = np.full(beats.shape, len(QUANT_DIVISIONS), dtype=np.int64)
    frac = np.mod(beats, 1.0)
    for k in range(len(QUANT_DIVISIONS) - 1, -1, -1):
        scaled = frac * QUANT_DIVISIONS[k]
        index[np.abs(scaled - np.round(scaled)) < 1e-3] = k
    return QUANT_COLORS[index]


class TrackLayout:
    """Pixel geometry of one player's track, scaled from a 720-pixel-high frame; arrows scroll ``spacing`` pixels
    a beat at 1x (StepMania's ArrowSpacing at this height)."""

    def __init__(self, frame: Frame, player: int, players: int) -> None:
        h = frame.height
        self.column = 0.095 * h
        self.arrow = self.column * 0.92
        centre = frame.width * (0.3 if players == 1 else (0.25 if player == 0 else 0.75))
        self.x = centre + DANCE_SINGLE.columns * self.column
        self.left = float(self.x[0] - self.column / 2)
        self.width = self.column * PANELS
        self.receptor_y = 0.16 * h
        self.spacing = pixels_per_spacing(h)
        self.bottom = h + self.arrow
        self.before = (self.receptor_y + self.arrow) / self.spacing  # spacings past the receptors still drawn
        self.after = (self.bottom - self.receptor_y) / self.spacing


DEFAULT_MOD = SpeedMod("x", 2.0)


def score_place(lay: TrackLayout, player: int, players: int, width: float) -> tuple[float, str, float]:
    """Where a player's score goes: beside the lane by the life bar, on the side away from the song's block
    (player 1 of two: left of the lane), never over the arrows; (x, text anchor, width it may take)."""
    gap = lay.column * 0.2
    if players > 1 and player == 0:
        return lay.left - gap, "topright", max(0.0, lay.left - gap - 4)
    right = lay.left + lay.width + gap
    return right, "topleft", max(0.0, width - right - 4)


class TrackView:
    """Draws every player's track for one chart each, each player at their own speed mod (``read_at``: the BPM
    an MMod reads the song at; by default its charts' top BPM)."""

    def __init__(self, charts: Sequence[Chart], mods: Sequence[SpeedMod] = (), read_at: float | None = None,
                 indicator: str = "off", windows: TimingWindows | None = None) -> None:
        self.charts = list(charts)
        span, best = (windows.w5, windows.w1) if windows is not None else (0.18, 0.0225)
        self.error_bars = [ErrorBar(indicator, span, best) for _ in self.charts]
        self.mods = [mods[p] if p < len(mods) else DEFAULT_MOD for p in range(len(self.charts))]
        if read_at is None:
            read_at = read_bpm(max((v for c in self.charts for _, v in c.timing.bpms), default=0.0))
        self.read_at = read_at
        self.scrollers = [ArrowScroller(c.notes, c.scroll, m, read_at) for c, m in zip(self.charts, self.mods,
                                                                                        strict=True)]

    def draw(self, frame: Frame, snapshot: PlaySnapshot, shown_t: float) -> list[TrackLayout]:
        """Draw ``snapshot`` (made at song time ``snapshot.t``) with the arrows where they are at ``shown_t``
        (the song time less the visual delay), over what the frame already holds (the stage, or the
        cleared background); returns each player's layout (the song HUD keeps clear of the lanes)."""
        players = len(self.charts)
        now = snapshot.t
        layouts = []
        with frame.batch.batched():  # the shapes between two texts go in one draw
            for p, chart in enumerate(self.charts):
                layout = TrackLayout(frame, p, players)
                layouts.append(layout)
                beat = float(chart.timing.beat_at(shown_t))
                play = snapshot.players[p]
                scroller = self.scrollers[p]
                self._draw_lane_backdrop(frame, layout)
                self._draw_receptors(frame, layout, play, beat)
                self._draw_holds(frame, layout, play, scroller, beat, shown_t)
                self._draw_notes(frame, layout, play, scroller, beat, shown_t)
                self._draw_hud(frame, layout, play, p, now)
        return layouts

    def _draw_lane_backdrop(self, frame: Frame, lay: TrackLayout) -> None:
        ui.rect(frame, lay.left - 6, 0, lay.width + 12, frame.height, LANE_BACKDROP, radius=0.0)

    def _draw_receptors(self, frame: Frame, lay: TrackLayout, play: PlayerSnapshot, beat: float) -> None:
        down = np.array(play.pressed, dtype=bool)
        pulse = 1.0 - 0.35 * (beat % 1.0) if beat >= 0 else 0.65
        colors = np.tile(np.array([0.85 * pulse, 0.85 * pulse, 0.9 * pulse, 1.0], np.float32), (PANELS, 1))
        colors[down] = (1.0, 1.0, 1.0, 1.0)
        sizes = np.where(down, lay.arrow * 0.92, lay.arrow)
        centers = np.stack([lay.x, np.full(PANELS, lay.receptor_y)], axis=1)
        frame.batch.draw(pack_instances(centers, np.stack([sizes, sizes], 1), PANEL_ROTATIONS, colors,
                                        Shape.RECEPTOR, 0.0))

    def _draw_holds(self, frame: Frame, lay: TrackLayout, play: PlayerSnapshot, scroller: ArrowScroller,
                    beat: float, t: float) -> None:
        notes = play.notes
        idx, head, tail = scroller.hold_offsets(beat, t)
        idx_keep = ~play.hidden[idx]
        if not idx_keep.any():
            return
        idx, head, tail = idx[idx_keep], head[idx_keep], tail[idx_keep]
        active = {h.note_index for h in play.holds}
        top = lay.receptor_y + np.minimum(head, tail) * lay.spacing
        bottom = lay.receptor_y + np.maximum(head, tail) * lay.spacing
        held = np.array([i in active for i in idx.tolist()], dtype=bool)
        top = np.where(held, np.maximum(top, lay.receptor_y), top)
        keep = (bottom > -lay.arrow) & (top < lay.bottom) & (bottom > top)
        if not keep.any():
            return
        idx, top, bottom, held = idx[keep], top[keep], bottom[keep], held[keep]
        dropped = np.isin(play.hold_outcome[idx], (Judgment.HOLD_NG, Judgment.HOLD_MISSED))  # greyed
        colors = np.where(held[:, None], (0.55, 1.0, 0.55, 0.95), (0.35, 0.8, 0.4, 0.85)).astype(np.float32)
        colors[dropped] = (0.4, 0.4, 0.4, 0.6)
        rolls = notes.kind[idx] == NoteKind.ROLL
        colors[rolls & ~dropped] = (1.0, 0.85, 0.3, 0.9)
        centers = np.stack([lay.x[notes.panel[idx]], (top + bottom) / 2], axis=1)
        sizes = np.stack([np.full(idx.size, lay.arrow * 0.62), bottom - top], axis=1)
        params = np.where(rolls, lay.arrow * 0.35, 0.0)
        frame.batch.draw(pack_instances(centers, sizes, 0.0, colors, Shape.HOLD, params))
        # Hold heads that are being held sit on the receptor.
        heads = np.stack([centers[:, 0], top], axis=1)[held]
        if heads.size:
            frame.batch.draw(pack_instances(heads, lay.arrow, np.take(PANEL_ROTATIONS, notes.panel[idx][held]),
                                            (0.7, 1.0, 0.7, 1.0), Shape.ARROW, lay.arrow * 0.06))

    def _draw_notes(self, frame: Frame, lay: TrackLayout, play: PlayerSnapshot, scroller: ArrowScroller,
                    beat: float, t: float) -> None:
        notes = play.notes
        idx, offsets = scroller.visible(beat, t, lay.before, lay.after)
        shown = ~play.hidden[idx]
        active = {h.note_index for h in play.holds}
        if active:  # held heads are drawn on the receptor by _draw_holds
            shown &= ~np.isin(idx, list(active))
        idx, y = idx[shown], lay.receptor_y + offsets[shown] * lay.spacing
        if not idx.size:
            return
        kinds = notes.kind[idx]
        centers = np.stack([lay.x[notes.panel[idx]], y], axis=1)
        mines = kinds == NoteKind.MINE
        arrows = ~mines
        if arrows.any():
            colors = quant_colors(notes.beat[idx][arrows])
            colors[kinds[arrows] == NoteKind.FAKE, 3] = 0.45
            lifts = kinds[arrows] == NoteKind.LIFT
            colors[lifts] = colors[lifts] * 0.5 + 0.5
            rot = np.take(PANEL_ROTATIONS, notes.panel[idx][arrows])
            # Later notes first, so earlier arrows are drawn on top of them.
            order = np.argsort(-centers[arrows, 1], kind="stable")
            frame.batch.draw(pack_instances(centers[arrows][order], lay.arrow, rot[order], colors[order],
                                            Shape.ARROW, lay.arrow * 0.06))
        if mines.any():
            frame.batch.draw(pack_instances(centers[mines], lay.arrow * 0.8, 0.0, (1.0, 0.3, 0.3, 1.0),
                                            Shape.MINE, 8.0))

    def _draw_hud(self, frame: Frame, lay: TrackLayout, live: PlayerSnapshot, p: int, now: float) -> None:
        h = frame.height
        cx = lay.left + lay.width / 2
        # Life bar above the receptors.
        bar_y, bar_h = h * 0.035, h * 0.03
        ui.rect(frame, lay.left, bar_y, lay.width, bar_h, (0.15, 0.15, 0.2, 0.9))
        life_color = (0.3, 1.0, 0.5, 1.0) if live.life > 0.25 else (1.0, 0.3, 0.3, 1.0)
        if live.life > 0:
            ui.rect(frame, lay.left, bar_y, lay.width * live.life, bar_h, life_color)
        if live.last_judgment is not None and now - live.last_judgment_t < JUDGMENT_SHOW_S:
            label, key = JUDGMENT_NAMES[live.last_judgment]
            age = (now - live.last_judgment_t) / JUDGMENT_SHOW_S
            color = (*ui.judgment_color(key)[:3], 1.0 - age * age)
            frame.text.draw(label, cx, h * 0.46, int(h * 0.07 * (1.1 - 0.1 * age)), color, anchor="center",
                            outline=max(2.0, h * 0.004))
        bar = self.error_bars[p]
        bar.observe(live.last_judgment_t, live.last_offset)
        bar.draw(frame, cx, lay.receptor_y + lay.arrow * 0.75, lay.width * 0.9, now)
        if live.combo >= 4:
            frame.text.draw(f"{live.combo} combo", cx, h * 0.54, int(h * 0.045), ui.TEXT, anchor="center",
                            max_width=lay.width, outline=2)
        if live.failed:
            frame.text.draw("FAILED", cx, h * 0.62, int(h * 0.08), ui.WARN, anchor="center", outline=3)
        x, anchor, room = score_place(lay, p, len(self.charts), frame.width)
        frame.text.draw(f"{live.score_percent:.2f}%", x, bar_y - h * 0.004, int(h * 0.045), ui.TEXT, anchor=anchor,
                        max_width=room, outline=2)
        chart = self.charts[p]
        frame.text.draw(f"{chart.difficulty} {chart.meter}", lay.left, h * 0.075, int(h * 0.03),
                        ui.difficulty_color(chart.difficulty), max_width=lay.width, outline=1)
