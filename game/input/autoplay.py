"""Autoplay: perfect panel events computed from a chart, for demos, tests and benchmarks.

Each panel is planned on its own as a list of down-intervals ``[press, release]``:

* taps press at their time and release ``tap_down_s`` later, or earlier so the
  panel is up again (at least ``MIN_GAP_S``, or half the spacing) before the
  next press on that panel;
* holds stay down until their end; rolls re-tap every quarter of the roll window;
* lifts press ``lift_lead_s`` before and release exactly at their time; a panel
  released less than ``reach_s`` before a lift stays down through it instead;
* mines: the panel is up over ``[mine - window - margin, mine + window + margin]``;
  a hold crossing a mine is let go before it and pressed again after it;
* fakes are ignored.

``reach_s`` is the judge's widest tap window (W5): an extra press that close
before a note head on its panel (a roll re-tap, a lift's lead-in, a hold's
re-press) would be judged as that head, and an extra release that close before
a lift as the lift, so such presses are dropped or moved and such releases merged.
Charts that contradict themselves (a note head or lift inside a mine's window on
its own panel) keep the note and take the mine; two lifts followed within the
reach by a head on one panel cannot be played perfectly by anyone.

The whole event list is computed once; ``poll`` only advances a pointer.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from game.chart.notes import PANELS, NoteKind, NoteTrack
from game.input.events import PanelEvent

MIN_GAP_S = 0.010  # up-time before a press that follows a release on the same panel
EDGE_MARGIN_S = 0.005  # clearance kept outside mine zones and judge reach
MIN_PIECE_S = 0.005  # shorter re-press pieces left by a mine cut are dropped


@dataclass
class _Down:
    """One planned down-interval of a panel."""

    start: float
    end: float
    press_required: bool  # the press is a judged note head (not a roll re-tap or a lift's lead-in)
    end_fixed: bool  # the release is judged (a lift), so it must not move


@dataclass(frozen=True)
class _Params:
    """The windows and timings a plan is made with."""

    roll_window_s: float
    mine_window_s: float
    reach_s: float
    tap_down_s: float
    lift_lead_s: float


class AutoplaySource:
    """An InputSource that plays ``notes`` perfectly for each of ``players``.

    Pass the judge's windows (``roll``, ``mine``, ``w5`` as ``reach_s``) when they
    differ from StepMania's defaults.
    """

    def __init__(
        self,
        notes: NoteTrack,
        players: Iterable[int] = (0,),
        *,
        roll_window_s: float = 0.5,
        mine_window_s: float = 0.09,
        reach_s: float = 0.18,
        tap_down_s: float = 0.05,
        lift_lead_s: float = 0.1,
    ) -> None:
        params = _Params(roll_window_s, mine_window_s, reach_s, tap_down_s, lift_lead_s)
        plans = [_plan_panel(notes, panel, params) for panel in range(PANELS)]
        t, player, panel, pressed = [], [], [], []
        for p in players:
            for pn, downs in enumerate(plans):
                for d in downs:
                    t += [d.start, d.end]
                    player += [p, p]
                    panel += [pn, pn]
                    pressed += [True, False]
        t_arr = np.asarray(t, dtype=np.float64)
        pressed_arr = np.asarray(pressed, dtype=bool)
        # Time order; at equal times releases first (a release and a press never swap), then player, panel.
        order = np.lexsort((np.asarray(panel), np.asarray(player), pressed_arr, t_arr))
        self._t = t_arr[order]
        self._events = [
            PanelEvent(int(player[i]), int(panel[i]), bool(pressed_arr[i]), float(t_arr[i])) for i in order
        ]
        self._next = 0

    @property
    def events(self) -> list[PanelEvent]:
        """The whole precomputed event list, in time order."""
        return list(self._events)

    def poll(self, now: float) -> list[PanelEvent]:
        """Every event with ``t <= now`` not returned before."""
        end = int(np.searchsorted(self._t, now, side="right"))
        if end <= self._next:
            return []
        out = self._events[self._next : end]
        self._next = end
        return out


def _plan_panel(notes: NoteTrack, panel: int, params: _Params) -> list[_Down]:
    """The down-intervals of one panel (see the module docstring for the rules)."""
    on_panel = notes.panel == panel
    wanted = _wanted_intervals(notes, on_panel, params)
    heads = [anchor for anchor, seg in wanted if seg.press_required]
    downs = _resolve(wanted, heads, params.reach_s + EDGE_MARGIN_S)
    mines = np.sort(notes.time[on_panel & (notes.kind == int(NoteKind.MINE))])
    downs = _cut_mines(downs, mines, params.mine_window_s + EDGE_MARGIN_S)
    return _drop_stray_presses(downs, params.reach_s + EDGE_MARGIN_S)


def _wanted_intervals(notes: NoteTrack, on_panel: np.ndarray, params: _Params) -> list[tuple[float, _Down]]:
    """(anchor time, interval) for every judged note on the panel, before they are fitted together."""
    wanted: list[tuple[float, _Down]] = []
    idx = np.flatnonzero(on_panel)
    times, ends = notes.time[idx].tolist(), notes.end_time[idx].tolist()
    for t, e, kind in zip(times, ends, notes.kind[idx], strict=True):
        if kind == NoteKind.TAP:
            wanted.append((t, _Down(t, t + params.tap_down_s, True, False)))
        elif kind == NoteKind.HOLD:
            wanted.append((t, _Down(t, max(e, t + params.tap_down_s), True, False)))
        elif kind == NoteKind.ROLL:
            step = params.roll_window_s / 4
            tap = min(params.tap_down_s, step / 2)
            taps = (t + step * np.arange(max(1, int(np.ceil((e - t) / step))))).tolist()
            wanted += [(ti, _Down(ti, ti + tap, k == 0, False)) for k, ti in enumerate(taps)]
        elif kind == NoteKind.LIFT:
            wanted.append((t, _Down(t - params.lift_lead_s, t, False, True)))
    wanted.sort(key=lambda a: a[0])
    return wanted


def _resolve(wanted: list[tuple[float, _Down]], heads: list[float], reach: float) -> list[_Down]:
    """Fit intervals together in anchor order: release before each press, merge lifts into a held panel."""
    out: list[_Down] = []
    for anchor, seg in wanted:
        if seg.end_fixed:
            _place_lift(out, anchor, seg, heads, reach)
            continue
        prev = out[-1] if out else None
        if prev is not None:
            if anchor <= prev.start:  # duplicate note on one panel: one press serves both
                prev.end = max(prev.end, seg.end)
                continue
            if not prev.end_fixed:
                prev.end = min(prev.end, anchor - min(MIN_GAP_S, (anchor - prev.start) / 2))
        out.append(seg)
    return out


def _place_lift(out: list[_Down], anchor: float, seg: _Down, heads: list[float], reach: float) -> None:
    """Add a lift at ``anchor`` to ``out``: its release is fixed, its press (or a merge) is chosen."""
    while out and _optional(out[-1]) and out[-1].start >= anchor - reach:
        out.pop()  # a roll re-tap this close would release onto the lift
    prev = out[-1] if out else None
    if prev is not None and prev.end_fixed and anchor <= prev.end:
        return  # duplicate lift: one release serves both
    k = bisect.bisect_right(heads, anchor)
    latest = heads[k] - reach if k < len(heads) else anchor  # a later press would reach the next head
    seg.start = min(seg.start, latest)
    for d in reversed(out[:-1]):  # earlier releases must not reach the lift either
        if d.end_fixed or d.end < anchor - reach:
            break
        if d.start < anchor - reach:
            d.end = anchor - reach
    if prev is not None and not prev.end_fixed and (
        prev.end >= anchor - reach or seg.start <= prev.end + MIN_GAP_S
    ):
        prev.end = anchor  # stay down through the lift: its release is the only one near it
        prev.end_fixed = True
        return
    if prev is not None:  # press after the previous release
        lo = prev.end + min(MIN_GAP_S, (anchor - prev.end) / 2)
        if seg.start < lo:  # squeezed: give up the up-time gap rather than reach the next head
            seg.start = (prev.end + latest) / 2 if prev.end < latest < lo else lo
    out.append(seg)


def _cut_mines(downs: list[_Down], mines: np.ndarray, half_width: float) -> list[_Down]:
    """Lift the panel over every mine zone, except where a judged press or release sits inside one."""
    if mines.size == 0:
        return downs
    z0, z1 = (mines - half_width).tolist(), (mines + half_width).tolist()
    out: list[_Down] = []
    for d in downs:
        pieces = [(d.start, d.end)]
        for lo, hi in zip(z0, z1, strict=True):
            if hi <= d.start or lo >= d.end:
                continue
            if (d.press_required and lo <= d.start <= hi) or (d.end_fixed and lo <= d.end <= hi):
                continue  # the chart contradicts itself: the note wins
            nxt = []
            for a, b in pieces:
                if lo > a:
                    nxt.append((a, min(b, lo)))
                if hi < b:
                    nxt.append((max(a, hi), b))
            pieces = nxt
        for a, b in pieces:
            keeps_press = a == d.start and d.press_required
            keeps_release = b == d.end and d.end_fixed
            if d.end_fixed and not (d.press_required or keeps_release):
                continue  # a lift's lead-in cut by a mine: only the piece that ends at the lift matters
            if keeps_press or keeps_release or b - a >= MIN_PIECE_S:
                out.append(_Down(a, b, keeps_press, keeps_release))
    return out


def _drop_stray_presses(downs: list[_Down], reach: float) -> list[_Down]:
    """Drop optional presses (roll re-taps, re-presses after a mine) that would be judged as the next head."""
    heads = [d.start for d in downs if d.press_required]
    out = []
    for d in downs:
        if _optional(d):
            k = bisect.bisect_right(heads, d.start)
            if k < len(heads) and heads[k] - d.start <= reach:
                continue
        out.append(d)
    return out


def _optional(d: _Down) -> bool:
    """An interval nothing judges (a roll re-tap, a re-press after a mine): it may be dropped."""
    return not (d.press_required or d.end_fixed)
