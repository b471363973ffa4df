"""One player's judge: turns timestamped panel events into judgments.

Every input is judged at its own timestamp, and everything that time alone decides
(a miss, a dropped hold, a finished hold, a mine passing under a held panel) is
settled at the instant it became certain -- its *deadline* -- not at the frame that
noticed it. ``process`` first settles every deadline strictly before the event's
time, then applies the event; ``advance(now)`` settles every deadline strictly
before ``now``. So the judgments and their order depend only on the events, never
on how often ``advance`` is called or with which ``now``.

Rules (StepMania's and ITGmania's ``Player::Step``; ``docs/RULES.md`` cites each):

* A press (or release) goes to one note only: the *nearest* unjudged note of any judged kind on its panel
  (tap, hold or roll head, lift, mine; ties go to the later note), and is then judged by that note's
  kind alone: a tap or head by the W1..W5 windows on a press, a lift on a release, a mine on a press
  within the mine window (with ``mines_on_press``). When that note cannot take the event (a press on a
  lift, a press too far from it), nothing is judged: a nearer mine or lift shields a tap behind it.
* A note is missed once it is further past than the preset's widest window (``TimingWindows.largest``:
  StepMania 0.5 s, ITG 0.3515 s); until then it stays a candidate and keeps taking presses.
  Window edges are inclusive (see ``windows.EDGE_TOLERANCE``).
* Lifts are judged like taps, on release. Fakes are never judged.
* Holds: after the head is hit the hold is alive; it is dropped (HOLD_NG, at ``release + hold window``)
  when let go longer than the hold window, and OK at its end otherwise. Re-pressing within the window
  (inclusive) saves it. Rolls ignore being held: each press re-arms them, and a gap longer than the roll
  window drops them at ``last tap + roll window``. A missed head leaves its hold HOLD_MISSED, judged at
  the tail (or at the head's miss, if that is later).
* Mines go off (MINE_HIT) when their panel is down as they pass (pressed before and not released at or
  before the mine's time) or, with ``mines_on_press``, when a press they are nearest to lands within the
  mine window. An avoided mine gets no judgment.
* A row (a jump) vanishes when its last note is judged, if the row's judgment (``game.play.rows``) is
  ``vanish_worst`` or better (default W3, StepMania's and ITG's ``MinTNSToHideNotes``; FA+ W4): W4/W5
  arrows keep scrolling. Holds and rolls vanish when finished OK, mines when they go off; missed and
  dropped notes stay visible.

A conforming source never sends an event earlier than one already processed or than
the last ``advance``; if one does, it is treated as happening at the judge's current
time, so the judgment history stays in time order.
"""

from __future__ import annotations

import math
from bisect import bisect_left
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from game.chart.notes import PANELS, NoteKind, NoteTrack
from game.input.events import PanelEvent
from game.play.rows import row_judgment
from game.play.windows import EDGE_TOLERANCE, Judgment, TimingWindows

_HEADS = (NoteKind.TAP, NoteKind.HOLD, NoteKind.ROLL)
_JUDGED = (*_HEADS, NoteKind.LIFT)
_CANDIDATES = (*_JUDGED, NoteKind.MINE)  # what a press or release can land on


class JudgmentEvent(NamedTuple):
    """A judgment as it happened: song time, note, judgment and tap offset (s, + = late)."""

    t: float
    note_index: int
    judgment: Judgment
    offset: float | None  # only for W1..W5 hits


class HoldState(NamedTuple):
    """A hold or roll whose head was hit and which is still alive, for drawing."""

    note_index: int
    panel: int
    kind: NoteKind
    held: bool  # panel currently down
    life: float  # 1 = safe, 0 = about to drop
    end_time: float


@dataclass
class _Body:
    """Mutable state of one live hold/roll body."""

    index: int
    panel: int
    roll: bool
    end: float  # when it completes: the tail, or the head hit if that came later
    released_at: float | None  # holds: when let go (None while held)
    last_tap: float  # rolls: time of the latest press
    missed: bool = False  # the head was missed: the body only waits for its tail

    def deadline(self, windows: TimingWindows) -> tuple[float, Judgment]:
        """When this body is decided if nothing else happens, and how."""
        if self.missed:
            return self.end, Judgment.HOLD_MISSED
        if self.roll:
            drop = self.last_tap + windows.roll + EDGE_TOLERANCE
        elif self.released_at is not None:
            drop = self.released_at + windows.hold + EDGE_TOLERANCE
        else:
            drop = math.inf
        return (drop, Judgment.HOLD_NG) if drop < self.end else (self.end, Judgment.HOLD_OK)


class Judge:
    """Judges one player's panel events against a ``NoteTrack``.

    Results per note (index = note index): ``judgment`` (int8 ``Judgment`` values, 0 =
    not judged), ``offset`` (seconds, NaN where no hit), ``hold_result`` (HOLD_OK /
    HOLD_NG / HOLD_MISSED or 0) and ``vanished`` (bool: stop drawing the arrow). ``events``
    lists every ``JudgmentEvent`` in the order it happened.
    """

    def __init__(self, notes: NoteTrack, windows: TimingWindows, vanish_worst: Judgment = Judgment.W3,
                 mines_on_press: bool = True) -> None:
        _validate(notes)
        self.notes = notes
        self.windows = windows
        self.vanish_worst = vanish_worst
        self.mines_on_press = mines_on_press
        n = len(notes)
        self.judgment = np.zeros(n, dtype=np.int8)
        self.offset = np.full(n, np.nan)
        self.hold_result = np.zeros(n, dtype=np.int8)
        self.vanished = np.zeros(n, dtype=bool)
        self.events: list[JudgmentEvent] = []

        # A press/release at t can land on note i iff time-reach <= t <= time+reach (see _Lane); note i
        # is missed once time passes hi[i] -- the same float, so the two never disagree.
        reach = windows.largest + EDGE_TOLERANCE
        self._hi = notes.time + reach
        self._mine_hi = notes.time + windows.mine + EDGE_TOLERANCE

        self._heads = np.flatnonzero(notes.mask(*_JUDGED))
        self._mines = np.flatnonzero(notes.mask(NoteKind.MINE))
        self._lanes = _lanes(notes, notes.mask(*_CANDIDATES), reach)
        self._rows: dict[int, list[int]] = {}
        for i in self._heads.tolist():
            self._rows.setdefault(int(notes.row[i]), []).append(i)
        self._row_left = {row: len(members) for row, members in self._rows.items()}
        self._head_ptr = 0  # first head that may still be unjudged
        self._mine_ptr = 0  # first mine not yet passed
        self._bodies: list[_Body] = []
        self._down = [False] * PANELS
        self._clock = -math.inf  # every deadline before this has been settled
        self.last_deadline = self._compute_last_deadline()

    # ---- queries -------------------------------------------------------------------------

    @property
    def clock(self) -> float:
        """Song time up to which this judge has settled everything."""
        return self._clock

    @property
    def panels_down(self) -> tuple[bool, ...]:
        """Which panels are currently down (for receptor glow)."""
        return tuple(self._down)

    def done(self, now: float) -> bool:
        """True once nothing can be judged any more at or after ``now``."""
        return now > self.last_deadline

    def active_holds(self, now: float) -> list[HoldState]:
        """Live holds and rolls with their life at ``now`` (1 while held, draining when let go)."""
        out = []
        for b in self._bodies:
            if b.missed:
                continue
            if b.roll:
                life = 1.0 - (now - b.last_tap) / self.windows.roll
            elif b.released_at is None:
                life = 1.0
            else:
                life = 1.0 - (now - b.released_at) / self.windows.hold
            kind = NoteKind.ROLL if b.roll else NoteKind.HOLD
            life = min(1.0, max(0.0, life))
            out.append(HoldState(b.index, b.panel, kind, self._down[b.panel], life,
                                 float(self.notes.end_time[b.index])))
        return out

    # ---- input and time --------------------------------------------------------------------

    def process(self, event: PanelEvent) -> list[JudgmentEvent]:
        """Apply one panel event at its own timestamp; return the judgments it caused."""
        if not 0 <= event.panel < PANELS:
            raise ValueError(f"panel event has panel {event.panel}, expected 0..{PANELS - 1}")
        t = float(event.t)
        if not math.isfinite(t):
            raise ValueError(f"panel event has no finite time: {event!r}")
        start = len(self.events)
        t = max(t, self._clock)  # late events are judged as happening now (see module doc)
        self._settle(t)
        self._clock = t
        if event.pressed:
            self._press(event.panel, t)
        else:
            self._release(event.panel, t)
        return self.events[start:]

    def advance(self, now: float) -> list[JudgmentEvent]:
        """Settle everything decided strictly before ``now``; return the new judgments."""
        start = len(self.events)
        if now > self._clock:
            self._settle(now)
            self._clock = now
        return self.events[start:]

    # ---- internals ----------------------------------------------------------------------------

    def _emit(self, t: float, index: int, judgment: Judgment, offset: float | None = None) -> None:
        self.events.append(JudgmentEvent(t, index, judgment, offset))

    def _press(self, panel: int, t: float) -> None:
        self._down[panel] = True
        for b in self._bodies:
            if b.panel == panel and not b.missed:
                if b.roll:
                    b.last_tap = t  # every press re-arms a roll
                else:
                    b.released_at = None  # re-grabbing a hold within the window saves it
        i = self._nearest(panel, t)
        if i is None:
            return
        kind = self.notes.kind[i]
        err = t - float(self.notes.time[i])
        if kind == NoteKind.MINE:
            if self.mines_on_press and abs(err) <= self.windows.mine + EDGE_TOLERANCE:
                self._mine_hit(i, t)
        elif kind != NoteKind.LIFT and self._hit(i, t) and kind in (NoteKind.HOLD, NoteKind.ROLL):
            end = max(float(self.notes.end_time[i]), t)
            self._bodies.append(_Body(i, panel, kind == NoteKind.ROLL, end, None, t))

    def _release(self, panel: int, t: float) -> None:
        self._down[panel] = False
        for b in self._bodies:
            if b.panel == panel and not b.roll and not b.missed and b.released_at is None:
                b.released_at = t
        i = self._nearest(panel, t)
        if i is not None and self.notes.kind[i] == NoteKind.LIFT:
            self._hit(i, t)

    def _nearest(self, panel: int, t: float) -> int | None:
        """The unjudged note of ``panel`` nearest to ``t`` within reach (ties: the later note)."""
        best, best_err = None, math.inf
        for i in self._lanes[panel].hits(t):
            err = abs(t - self.notes.time[i])
            if self.judgment[i] == 0 and err <= best_err:
                best, best_err = i, err
        return best

    def _hit(self, i: int, t: float) -> bool:
        """Judge note ``i`` hit at ``t`` by the tap windows; False when ``t`` is outside them."""
        err = t - float(self.notes.time[i])
        judgment = self.windows.classify(abs(err))
        if judgment is None:
            return False
        self.judgment[i] = judgment
        self.offset[i] = err
        self._emit(t, i, judgment, err)
        self._row_judged(i)
        return True

    def _row_judged(self, i: int) -> None:
        """Note ``i`` was judged: when its row is complete, the row vanishes if judged well enough."""
        row = int(self.notes.row[i])
        self._row_left[row] -= 1
        if self._row_left[row]:
            return
        members = self._rows[row]
        panel = self.notes.panel
        judgment, _ = row_judgment((int(panel[k]), Judgment(int(self.judgment[k])),
                                    None if math.isnan(self.offset[k]) else float(self.offset[k])) for k in members)
        if judgment <= self.vanish_worst:
            for k in members:
                if self.notes.kind[k] in (NoteKind.TAP, NoteKind.LIFT):
                    self.vanished[k] = True

    def _mine_hit(self, i: int, t: float) -> None:
        self.judgment[i] = Judgment.MINE_HIT
        self.vanished[i] = True
        self._emit(t, i, Judgment.MINE_HIT)

    def _settle(self, until: float) -> None:
        """Apply, in time order, every deadline strictly before ``until``."""
        while True:
            # Candidates are (deadline, rank, body index); rank orders equal deadlines: heads, mines, bodies.
            heads, mines = self._heads, self._mines
            while self._head_ptr < len(heads) and self.judgment[heads[self._head_ptr]] != 0:
                self._head_ptr += 1
            best: tuple[float, int, int] | None = None
            if self._head_ptr < len(heads):
                best = (float(self._hi[heads[self._head_ptr]]), 0, -1)
            if self._mine_ptr < len(mines):
                cand = (float(self.notes.time[mines[self._mine_ptr]]), 1, -1)
                best = cand if best is None or cand < best else best
            for k, b in enumerate(self._bodies):
                cand = (b.deadline(self.windows)[0], 2, k)
                best = cand if best is None or cand < best else best
            if best is None or not until > best[0]:
                return
            d, rank, k = best
            if rank == 0:
                self._miss(int(heads[self._head_ptr]), d)
            elif rank == 1:
                i = int(mines[self._mine_ptr])
                self._mine_ptr += 1
                if self.judgment[i] == 0 and self._down[self.notes.panel[i]]:
                    self._mine_hit(i, d)
            else:
                body = self._bodies.pop(k)
                self._finish_body(body, body.deadline(self.windows)[1], d)

    def _miss(self, i: int, d: float) -> None:
        self.judgment[i] = Judgment.MISS
        self._emit(d, i, Judgment.MISS)
        self._row_judged(i)
        kind = self.notes.kind[i]
        if kind in (NoteKind.HOLD, NoteKind.ROLL):
            end = max(float(self.notes.end_time[i]), d)
            self._bodies.append(_Body(i, int(self.notes.panel[i]), kind == NoteKind.ROLL, end, None, d,
                                      missed=True))

    def _finish_body(self, body: _Body, result: Judgment, d: float) -> None:
        self.hold_result[body.index] = result
        if result == Judgment.HOLD_OK:
            self.vanished[body.index] = True
        self._emit(d, body.index, result)

    def _compute_last_deadline(self) -> float:
        """The latest instant at which anything can still be judged."""
        notes, last = self.notes, -math.inf
        if len(self._heads):
            last = max(last, float(self._hi[self._heads].max()))
            bodies = notes.mask(NoteKind.HOLD, NoteKind.ROLL)
            if bodies.any():
                last = max(last, float(notes.end_time[bodies].max()))
        if len(self._mines):
            last = max(last, float(self._mine_hi[self._mines].max()))
        return last


@dataclass(frozen=True)
class _Lane:
    """One panel's notes of some kinds, with their window bounds as plain floats for bisecting."""

    idx: list[int]
    lo: list[float]
    hi: list[float]

    def hits(self, t: float) -> list[int]:
        """Note indices whose window ``[lo, hi]`` contains ``t`` (lo and hi are both sorted)."""
        out = []
        k = bisect_left(self.hi, t)
        while k < len(self.idx) and self.lo[k] <= t:
            out.append(self.idx[k])
            k += 1
        return out


def _lanes(notes: NoteTrack, mask: np.ndarray, reach: float) -> list[_Lane]:
    """Per panel, the masked notes with windows ``time +- reach``."""
    lanes = []
    for p in range(PANELS):
        idx = np.flatnonzero(mask & (notes.panel == p))
        time = notes.time[idx]
        lanes.append(_Lane(idx.tolist(), (time - reach).tolist(), (time + reach).tolist()))
    return lanes


def _validate(notes: NoteTrack) -> None:
    """Reject tracks the judge cannot work with, naming the problem."""
    n = len(notes)
    for name in ("beat", "end_time", "end_beat", "panel", "kind", "row"):
        if getattr(notes, name).shape != (n,):
            raise ValueError(f"note track: {name} has shape {getattr(notes, name).shape}, expected ({n},)")
    if n == 0:
        return
    if not np.all(np.isfinite(notes.time)) or not np.all(np.isfinite(notes.end_time)):
        raise ValueError("note track: note times must be finite")
    if np.any(np.diff(notes.time) < 0):
        raise ValueError("note track: notes are not sorted by time")
    if notes.panel.min() < 0 or notes.panel.max() >= PANELS:
        raise ValueError(f"note track: panels must be 0..{PANELS - 1}")
    if not np.all(np.isin(notes.kind, [int(k) for k in NoteKind])):
        raise ValueError("note track: unknown note kind")
    if np.any(notes.end_time < notes.time):
        raise ValueError("note track: a note ends before it starts")
