"""Beat <-> song-time conversion for one chart, precomputed once as numpy tables.

Semantics (simfile 2.1 ``simfile.timing.engine.TimingEngine``, ported event for event):

* Beat 0 is at ``-offset`` seconds. Events are ordered by beat, and on one beat by kind:
  warp start, warp end, BPM change, delay, delay end, stop, stop end. A note's time is the
  time its beat is *reached*: after a delay on that beat, before a stop on that beat.
* Warps (overlapping ones merged) take no time; a note inside ``[start, start + length)`` is
  unhittable unless a stop or delay sits on its beat. Several stops on one beat count once
  (the last one's length), as in the engine.
* Before beat 0 the first BPM extends backwards; ``bpm_at`` ignores stops and warps. Where
  several BPMs share beat 0 the last one wins (the engine uses the first one before beat 0).
* ``from_timing_data`` rounds warp lengths to 1/48 beat, as the engine does.

Beyond the engine, where it is undefined or differs from StepMania:

* Negative BPMs and negative stops are StepMania's old way of writing warps. The engine would
  let time run backwards; we follow StepMania and hold the time at its running maximum
  instead: from the beat where time would first go back until the beat where it has caught
  up again, the chart is warped (those beats are unhittable and all sit at the warp's time).
  A debt that is never repaid (a stop of -1e300 s, a negative BPM that lasts to the end of the
  chart) warps the rest of the chart, as StepMania's "warp that never ends" does: ``beat_at`` then
  jumps past every note. Outside those regions the times equal the engine's exactly.
* Negative delays are ignored, as StepMania's loaders do (they keep only positive ones; a zero
  delay still marks its beat, as in the engine).
* A first BPM after beat 0 extends back to beat 0; stops and delays before beat 0 and warps of
  length <= 0 are ignored; a warp that starts before beat 0 is clipped to it.
* Rejected with ValueError (no NaN/inf can come out): no BPM, a non-finite value, a BPM <= 0
  at beat 0, a BPM of exactly 0 anywhere, values so extreme that song time overflows a float.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
from simfile.timing import Beat, TimingData
from simfile.types import Chart as SimfileChart
from simfile.types import Simfile

__all__ = ["TimingMap"]

# Event kinds in the engine's same-beat order (simfile.timing.engine.EventTag).
_WARP, _WARP_END, _BPM, _DELAY, _DELAY_END, _STOP, _STOP_END = range(7)
_PAUSES = (_STOP, _DELAY)
BOUNDARY_EPS = 1e-9  # beats: far below any note grid (1/192 beat), far above float sums' rounding
_PAUSE_ENDS = (_STOP_END, _DELAY_END)
ENDLESS_WARP_BEAT = 99_999_999.0  # where StepMania ends a warp that never ends (NotesLoaderSM.cpp)

Pairs = Sequence[tuple[float, float]]


def _clean(pairs: Iterable[tuple[float, float]], what: str) -> list[tuple[float, float]]:
    """(beat, value) pairs as floats, sorted by beat (stable), all finite."""
    out = [(float(b), float(v)) for b, v in pairs]
    for b, v in out:
        if not (math.isfinite(b) and math.isfinite(v)):
            raise ValueError(f"{what} {v!r} at beat {b!r} is not a finite number")
    return sorted(out, key=lambda p: p[0])


def _merge_warps(warps: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Warps as disjoint (start, end) beat ranges, overlapping ones merged (engine behaviour)."""
    ranges: list[tuple[float, float]] = []
    for beat, length in warps:
        start, end = max(beat, 0.0), beat + length
        if length <= 0 or end <= 0:
            continue
        if ranges and start <= ranges[-1][1]:
            ranges[-1] = (ranges[-1][0], max(ranges[-1][1], end))
        else:
            ranges.append((start, end))
    return ranges


def _as_output(result: np.ndarray, query: np.ndarray) -> np.ndarray | float:
    """A float for a scalar query, else the array."""
    return float(result) if query.ndim == 0 else result


class TimingMap:
    """One chart's timing: vectorised beat -> seconds, seconds -> beat, BPM and hittability.

    Inputs are ``(beat, value)`` pairs: BPMs, stops and delays in seconds, warps in beats. The
    cleaned inputs are kept as ``bpms``, ``stops``, ``delays`` (sorted) and ``warps`` (merged,
    as ``(start, end)`` beat ranges) for display; queries accept floats or arrays.
    """

    def __init__(
        self,
        offset: float,
        bpms: Pairs,
        stops: Pairs = (),
        delays: Pairs = (),
        warps: Pairs = (),
    ) -> None:
        offset = float(offset)
        if not math.isfinite(offset):
            raise ValueError(f"offset {offset!r} is not a finite number")
        bpm_list = _clean(bpms, "BPM")
        if not bpm_list:
            raise ValueError("no BPM given")
        stop_list = [p for p in _clean(stops, "stop") if p[0] >= 0]
        delay_list = [p for p in _clean(delays, "delay") if p[0] >= 0 and p[1] >= 0]
        warp_ranges = _merge_warps(_clean(warps, "warp"))
        self.offset = offset
        self.bpms: tuple[tuple[float, float], ...] = tuple(bpm_list)
        self.stops: tuple[tuple[float, float], ...] = tuple(stop_list)
        self.delays: tuple[tuple[float, float], ...] = tuple(delay_list)
        self.warps: tuple[tuple[float, float], ...] = tuple(warp_ranges)

        at_start = [v for b, v in bpm_list if b <= 0]
        first_bpm = at_start[-1] if at_start else bpm_list[0][1]
        if first_bpm <= 0:
            raise ValueError(f"BPM {first_bpm:g} at beat 0 is not positive")
        later = [(b, v) for b, v in bpm_list if b > 0]
        for b, v in later:
            if v == 0:
                raise ValueError(f"BPM 0 at beat {b:.3f} would stop the song forever")
        self.first_bpm = first_bpm
        self._bpm_beats = np.array([0.0] + [b for b, _ in later])
        self._bpm_values = np.array([first_bpm] + [v for _, v in later])

        events: list[tuple[float, int, float]] = [(s, _WARP, 0.0) for s, _ in warp_ranges]
        events += [(e, _WARP_END, 0.0) for _, e in warp_ranges]
        events += [(b, _BPM, v) for b, v in later]
        events += [(b, tag, v) for b, v in delay_list for tag in (_DELAY, _DELAY_END)]
        events += [(b, tag, v) for b, v in stop_list for tag in (_STOP, _STOP_END)]
        events.sort(key=lambda e: (e[0], e[1]))  # stable: same-kind events keep file order
        self._build_states(first_bpm, events)
        self._build_inverse()

    @classmethod
    def from_timing_data(cls, data: TimingData) -> TimingMap:
        """Build from ``simfile.timing.TimingData`` (Beat fractions and Decimals)."""

        def pairs(values: Iterable) -> list[tuple[float, float]]:
            return [(float(e.beat), float(e.value)) for e in values]

        # Warp lengths are beats, and the engine rounds them to a tick (1/48 beat) like any beat.
        warps = [(float(e.beat), float(Beat(e.value))) for e in data.warps]
        return cls(float(data.offset), pairs(data.bpms), pairs(data.stops), pairs(data.delays), warps)

    @classmethod
    def from_simfile(cls, sim: Simfile, chart: SimfileChart | None = None) -> TimingMap:
        """Build from a simfile (and chart, for .ssc split timing) via ``TimingData``."""
        return cls.from_timing_data(TimingData(sim, chart))

    # -- construction -------------------------------------------------------------------------

    def _build_states(self, first_bpm: float, events: list[tuple[float, int, float]]) -> None:
        """Run the engine's state machine once: one row per event, with its time and slope."""
        beats, tags, values, times = [0.0], [_BPM], [first_bpm], [0.0 - self.offset]  # no -0.0
        slopes, warped = [60.0 / first_bpm], [False]
        bpm, in_warp = first_bpm, False
        for beat, tag, value in events:
            elapsed = (beat - beats[-1]) * slopes[-1]
            if tags[-1] in _PAUSES and tag in _PAUSE_ENDS:
                elapsed += values[-1]
            if tag == _BPM:
                bpm = value
            elif tag in (_WARP, _WARP_END):
                in_warp = tag == _WARP
            beats.append(beat)
            tags.append(tag)
            values.append(value)
            times.append(times[-1] + elapsed)
            slopes.append(0.0 if in_warp else 60.0 / bpm)
            warped.append(in_warp)
        self._beat = np.array(beats)
        self._tag = np.array(tags, dtype=np.int8)
        self._time = np.array(times)
        self._slope = np.array(slopes)
        if not (np.isfinite(self._time).all() and np.isfinite(self._slope).all()):
            raise ValueError("timing values too extreme: song time overflows")
        self._warped = np.array(warped)
        # A note on a stop's beat is timed before the stop: step back over trailing stop ends.
        back = np.arange(len(beats))
        for k in range(1, len(beats)):
            if tags[k] == _STOP_END:
                back[k] = back[k - 1] if tags[k - 1] == _STOP_END else k - 1
        self._before_stop_end = back

    def _build_inverse(self) -> None:
        """Clamp time to its running maximum (negative BPMs/stops become warps) and build the
        monotonic (beat, time) knots that ``beat_at`` inverts."""
        beats, times, slopes = self._beat.tolist(), self._time.tolist(), self._slope.tolist()
        n = len(beats)
        peak = times[0]
        floor = np.empty(n)
        knot_beat, knot_time = [beats[0]], [times[0]]
        starts: list[float] = []
        ends: list[float] = []
        open_at: float | None = None  # beat where the current backwards-time region began

        def knot(beat: float, time: float) -> None:
            knot_beat.append(beat)
            knot_time.append(max(time, knot_time[-1]))

        for k in range(n):
            b0, t0, slope = beats[k], times[k], slopes[k]
            b1 = beats[k + 1] if k + 1 < n else math.inf
            if k > 0:
                if t0 >= peak:
                    if open_at is not None:
                        starts.append(open_at)
                        ends.append(b0)
                        open_at = None
                    if t0 > peak:
                        knot(b0, t0)  # a stop or delay: time jumps on one beat
                        peak = t0
                elif open_at is None:
                    open_at = b0  # a negative stop
            floor[k] = peak
            if slope < 0 and open_at is None:
                open_at = b0  # a negative BPM
            if slope > 0 and t0 < peak:
                cross = b0 + (peak - t0) / slope  # where time catches up with its peak
                if cross < b1:
                    assert open_at is not None
                    starts.append(open_at)
                    ends.append(cross)
                    open_at = None
                    knot(cross, peak)
            if k + 1 < n:
                end = t0 + slope * (b1 - b0)
                knot(b1, max(end, peak))
                peak = max(end, peak)
        if open_at is not None:  # time never catches up again: the rest of the chart is warped
            starts.append(open_at)
            ends.append(math.inf)
        self._floor = floor
        self._back_starts = np.array(starts)
        self._back_ends = np.array(ends)
        kb, kt = np.array(knot_beat), np.array(knot_time)
        rate = np.zeros(len(kb))
        dt = np.diff(kt)
        np.divide(np.diff(kb), dt, out=rate[:-1], where=dt > 0)
        rate[-1] = 1.0 / slopes[-1] if slopes[-1] > 0 else 0.0
        if open_at is not None:
            # StepMania's warp that never ends (NotesLoaderSM: warpend = 99999999): from the time it starts the
            # shown beat jumps past every note, as over any warp.
            kb, kt, rate = np.append(kb, ENDLESS_WARP_BEAT), np.append(kt, kt[-1]), np.append(rate, 0.0)
        self._knot_beat, self._knot_time, self._knot_rate = kb, kt, rate
        self.endless_warp_from = None if open_at is None else float(open_at)  # beat of a warp that never ends

    # -- queries ------------------------------------------------------------------------------

    def seconds_at(self, beats: np.ndarray | float) -> np.ndarray | float:
        """Song seconds (float64) at which each beat is reached: a note's hit time."""
        b = np.asarray(beats, dtype=np.float64)
        raw_idx = np.searchsorted(self._beat, b, side="right") - 1
        idx = np.maximum(raw_idx, 0)
        on_beat = self._beat[idx] == b
        idx = np.where(on_beat, self._before_stop_end[idx], idx)
        t = self._time[idx] + self._slope[idx] * (b - self._beat[idx])
        t = np.where(raw_idx < 0, t, np.maximum(t, self._floor[idx]))
        return _as_output(t, b)

    def beat_at(self, seconds: np.ndarray | float) -> np.ndarray | float:
        """The beat shown at a song time, for scrolling: constant during stops and delays,
        jumping over warps (the latest beat whose time is <= ``seconds``)."""
        t = np.asarray(seconds, dtype=np.float64)
        kb, kt = self._knot_beat, self._knot_time
        i = np.searchsorted(kt, t, side="right") - 1
        ic = np.maximum(i, 0)
        beat = kb[ic] + (t - kt[ic]) * self._knot_rate[ic]
        beat = np.where(i < 0, kb[0] + (t - kt[0]) * (self.first_bpm / 60.0), beat)
        return _as_output(beat, t)

    def bpm_at(self, beats: np.ndarray | float) -> np.ndarray | float:
        """The BPM in effect at each beat (stops and warps do not change it)."""
        b = np.asarray(beats, dtype=np.float64)
        idx = np.maximum(np.searchsorted(self._bpm_beats, b, side="right") - 1, 0)
        return _as_output(self._bpm_values[idx], b)

    def hittable(self, beats: np.ndarray | float) -> np.ndarray | bool:
        """False for beats inside a warp (explicit, or from a negative BPM/stop): StepMania
        turns notes there into fakes."""
        b = np.asarray(beats, dtype=np.float64)
        # a beat within BOUNDARY_EPS of a segment's start is on it: a warp's end summed in floats
        # (2.75 + 160/48 = 6.0833333333333334) must not swallow the note written at its end (292/48)
        raw_idx = np.searchsorted(self._beat, b + BOUNDARY_EPS, side="right") - 1
        idx = np.maximum(raw_idx, 0)
        tag = self._tag[idx]
        ends_pause_here = ((tag == _STOP_END) | (tag == _DELAY_END)) & (np.abs(self._beat[idx] - b) <= BOUNDARY_EPS)
        explicit = self._warped[idx] & (raw_idx >= 0) & ~ends_pause_here
        implicit = np.zeros(b.shape, dtype=bool)
        if len(self._back_starts):
            j = np.searchsorted(self._back_starts, b, side="right") - 1
            implicit = (j >= 0) & (b < self._back_ends[np.maximum(j, 0)])
        ok = ~(explicit | implicit)
        return bool(ok) if b.ndim == 0 else ok

    def __repr__(self) -> str:
        return (
            f"TimingMap(offset={self.offset:g}, bpms={len(self.bpms)}, stops={len(self.stops)}, "
            f"delays={len(self.delays)}, warps={len(self.warps)})"
        )
