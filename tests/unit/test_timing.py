"""TimingMap against simfile's own TimingEngine (the oracle), plus StepMania's odd cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
import simfile
from hypothesis import given, settings
from hypothesis import strategies as st
from simfile.timing import Beat, TimingData
from simfile.timing.engine import TimingEngine

from game.chart.timing import TimingMap

TICKS = 48  # simfile rounds every beat to 1/48


def _maps(header: str) -> tuple[TimingMap, TimingEngine]:
    data = TimingData(simfile.loads(header))
    return TimingMap.from_timing_data(data), TimingEngine(data)


def _ticks(last_beat: int, first_beat: int = -2) -> tuple[list[Beat], np.ndarray]:
    ticks = range(first_beat * TICKS, last_beat * TICKS + 1)
    return [Beat(t, TICKS) for t in ticks], np.array([t / TICKS for t in ticks])


ORACLE_CASES = {
    "bpm changes + offset": "#OFFSET:0.123;#BPMS:0=120,4=180.5,6.5=90,10=240;",
    "negative offset": "#OFFSET:-1.5;#BPMS:0=150;",
    "stops and delays": "#BPMS:0=120,8=200;#STOPS:2=0.5,3.25=1,8=0.75;#DELAYS:1=0.25,3.25=0.4,9=2;",
    "stop + delay + bpm on one beat": "#BPMS:0=100,4=200;#STOPS:4=1;#DELAYS:4=0.5;",
    "duplicate stops on a beat": "#BPMS:0=120;#STOPS:2=1,2=0.25;",
    "duplicate bpms on a beat": "#BPMS:0=60,4=90,4=180;",
    "warps": "#BPMS:0=120,5=60;#WARPS:2=1,4=2.5;",
    "overlapping warps": "#BPMS:0=120;#WARPS:2=3,3=1,4=4;",
    "warp at beat 0": "#BPMS:0=120;#WARPS:0=1.5;",
    "stop and delay inside a warp": "#BPMS:0=120;#WARPS:2=4;#STOPS:3=1;#DELAYS:4=0.5;",
    "bpm change inside a warp": "#BPMS:0=120,3=60;#WARPS:2=4;",
    "zero-length segments": "#BPMS:0=120;#STOPS:1=0,2=0;#DELAYS:3=0;#WARPS:4=0;",
    "extreme bpms": "#BPMS:0=120,4=0.001,4.5=100000,8=120;",
}


@pytest.mark.parametrize("header", ORACLE_CASES.values(), ids=ORACLE_CASES.keys())
def test_seconds_and_hittable_match_engine_on_every_tick(header: str) -> None:
    tm, engine = _maps(header)
    oracle_beats, beats = _ticks(16)
    expected = np.array([engine.time_at(b) for b in oracle_beats])
    got = tm.seconds_at(beats)
    assert got.dtype == np.float64
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(tm.hittable(beats), [engine.hittable(b) for b in oracle_beats])
    np.testing.assert_array_equal(tm.bpm_at(beats[beats >= 0]),
                                  [float(engine.bpm_at(b)) for b in oracle_beats if b >= 0])


def test_offset_stop_and_delay_semantics() -> None:
    tm, _ = _maps("#OFFSET:0.5;#BPMS:0=60;#STOPS:2=1;#DELAYS:4=2;")
    assert tm.seconds_at(0.0) == -0.5  # beat 0 is at -offset
    assert tm.seconds_at(2.0) == 1.5  # a note on a stop is hit when the stop starts
    assert tm.seconds_at(3.0) == 3.5
    assert tm.seconds_at(4.0) == 6.5  # a note on a delay is hit when the delay ends
    assert tm.beat_at(np.array([1.5, 2.0, 2.49])).tolist() == [2.0, 2.0, 2.0]  # frozen during the stop
    assert tm.beat_at(np.array([4.5, 6.0, 6.5])).tolist() == [4.0, 4.0, 4.0]  # and during the delay
    assert tm.beat_at(-1.5) == pytest.approx(-1.0)  # before beat 0 the first BPM runs backwards


def test_beat_at_skips_warps() -> None:
    tm, _ = _maps("#BPMS:0=120;#WARPS:4=4;")
    assert tm.seconds_at(np.array([4.0, 6.0, 8.0])).tolist() == [2.0, 2.0, 2.0]
    assert tm.beat_at(2.0) == 8.0
    assert tm.beat_at(2.25) == pytest.approx(8.5)
    assert tm.hittable(np.array([3.99, 4.0, 7.99, 8.0])).tolist() == [True, False, False, True]


def test_negative_bpm_is_a_warp_until_time_catches_up() -> None:
    # 120 BPM, -120 for one beat from beat 8: time goes back 0.5 s and is repaid by beat 10.
    tm, engine = _maps("#BPMS:0=120,8=-120,9=120;")
    beats = np.array([7.0, 8.0, 8.5, 9.0, 9.5, 10.0, 12.0])
    assert tm.hittable(beats).tolist() == [True, False, False, False, False, True, True]
    np.testing.assert_allclose(tm.seconds_at(beats), [3.5, 4.0, 4.0, 4.0, 4.0, 4.0, 5.0], atol=1e-12)
    for b in (7, 10, 12, 40):  # outside the warp the engine agrees
        assert tm.seconds_at(float(b)) == pytest.approx(engine.time_at(Beat(b)), abs=1e-9)
    assert tm.beat_at(4.0) == pytest.approx(10.0)
    assert tm.beat_at(3.99) == pytest.approx(7.98)


def test_negative_stop_is_a_warp() -> None:
    tm, engine = _maps("#BPMS:0=120;#STOPS:4=-1;")
    beats = np.array([3.5, 4.0, 5.0, 5.99, 6.0, 7.0])
    assert tm.hittable(beats).tolist() == [True, False, False, False, True, True]
    np.testing.assert_allclose(tm.seconds_at(beats), [1.75, 2.0, 2.0, 2.0, 2.0, 2.5], atol=1e-12)
    assert tm.seconds_at(7.0) == pytest.approx(engine.time_at(Beat(7)))
    assert tm.beat_at(2.0) == pytest.approx(6.0)


@pytest.mark.parametrize(
    "header",
    ["#BPMS:0=0.001,1=120;", "#BPMS:0=100000;", "#BPMS:0=120,2=-0.001,2.01=120;",
     "#BPMS:0=120,2=100000,3=-100000,4=120;#STOPS:5=-100;", "#BPMS:0=120,4=0.001;#STOPS:4=0;#WARPS:4=0;"],
)
def test_extreme_values_stay_finite_and_monotonic(header: str) -> None:
    tm, _ = _maps(header)
    beats = np.linspace(-4, 64, 5000)
    seconds = tm.seconds_at(beats)
    assert np.isfinite(seconds).all() and (np.diff(seconds) >= 0).all()
    back = tm.beat_at(np.linspace(seconds[0] - 1, seconds[-1] + 1, 5000))
    assert np.isfinite(back).all() and (np.diff(back) >= 0).all()
    assert np.isfinite(tm.bpm_at(beats)).all()


def test_first_bpm_after_beat_zero_extends_back() -> None:
    tm = TimingMap(0.0, [(4.0, 120.0), (8.0, 60.0)])
    assert tm.seconds_at(4.0) == 2.0 and tm.seconds_at(9.0) == 5.0
    assert tm.bpm_at(0.0) == 120.0


def test_duplicate_bpms_on_beat_zero_last_one_wins_everywhere() -> None:
    # The engine uses the first one before beat 0 and the last one after it; we use the last one.
    tm, engine = _maps("#BPMS:0=60,0=120;")
    assert tm.bpm_at(-1.0) == tm.bpm_at(1.0) == 120.0
    assert tm.seconds_at(-1.0) == -0.5 and tm.seconds_at(1.0) == engine.time_at(Beat(1)) == 0.5


def test_scalar_in_scalar_out() -> None:
    tm = TimingMap(0.0, [(0.0, 120.0)])
    assert isinstance(tm.seconds_at(1.0), float) and isinstance(tm.beat_at(0.5), float)
    assert isinstance(tm.bpm_at(1.0), float) and isinstance(tm.hittable(1.0), bool)
    assert tm.seconds_at(np.array([[1.0, 2.0]])).shape == (1, 2)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"bpms": []}, "no BPM"),
        ({"bpms": [(0.0, -120.0)]}, "at beat 0 is not positive"),
        ({"bpms": [(0.0, 0.0)]}, "at beat 0 is not positive"),
        ({"bpms": [(0.0, math.nan)]}, "not a finite number"),
        ({"bpms": [(0.0, math.inf)]}, "not a finite number"),
        ({"bpms": [(0.0, 120.0), (8.0, 0.0)]}, "BPM 0 at beat 8.000"),
        ({"bpms": [(0.0, 120.0)], "stops": [(1.0, math.nan)]}, "stop nan"),
        ({"bpms": [(0.0, 120.0)], "offset": math.inf}, "offset"),
        ({"bpms": [(0.0, 120.0), (1.0, 1e-310), (2.0, 120.0)]}, "overflows"),
        ({"bpms": [(0.0, 120.0)], "stops": [(1.0, 1e308), (2.0, 1e308)]}, "overflows"),
    ],
)
def test_rejects_nonsense(kwargs: dict, message: str) -> None:
    kwargs.setdefault("offset", 0.0)
    with pytest.raises(ValueError, match=message):
        TimingMap(**kwargs)


def test_unsorted_input_is_sorted_and_bad_segments_ignored() -> None:
    tm = TimingMap(0.0, [(4.0, 60.0), (0.0, 120.0)], stops=[(-1.0, 5.0)], warps=[(2.0, -1.0), (-1.0, 2.0)])
    assert tm.bpms == ((0.0, 120.0), (4.0, 60.0))
    assert tm.stops == () and tm.warps == ((0.0, 1.0),)
    assert tm.seconds_at(5.0) == 2.5


# -- property tests against the oracle ---------------------------------------------------------

_tick = st.integers(0, 32 * TICKS)
_events = st.lists(st.tuples(_tick, st.floats(0, 3)), max_size=6)


@st.composite
def _timing_text(draw: st.DrawFn, warps: bool) -> str:
    bpms = [(0, draw(st.floats(1, 1000)))]
    bpms += draw(st.lists(st.tuples(_tick, st.floats(1, 1000)), max_size=6))
    warp_list = draw(st.lists(st.tuples(_tick, st.integers(0, 6 * TICKS)), max_size=3)) if warps else []

    def fmt(pairs: list, scale: float = 1.0) -> str:
        return ",".join(f"{b / TICKS:.3f}={v * scale:.3f}" for b, v in sorted(pairs, key=lambda p: p[0]))

    return (f"#OFFSET:{draw(st.floats(-2, 2)):.3f};#BPMS:{fmt(bpms)};#STOPS:{fmt(draw(_events))};"
            f"#DELAYS:{fmt(draw(_events))};#WARPS:{fmt(warp_list, 1 / TICKS)};")


@settings(max_examples=120, deadline=None)
@given(_timing_text(warps=True), st.lists(_tick, min_size=1, max_size=40))
def test_random_timing_matches_engine(header: str, ticks: list[int]) -> None:
    tm, engine = _maps(header)
    data = engine.timing_data
    event_ticks = [int(e.beat * TICKS) for e in (*data.bpms, *data.stops, *data.delays, *data.warps)]
    ticks = ticks + event_ticks
    oracle_beats = [Beat(t, TICKS) for t in ticks]
    beats = np.array([t / TICKS for t in ticks])
    expected = [engine.time_at(b) for b in oracle_beats]
    np.testing.assert_allclose(tm.seconds_at(beats), expected, rtol=0, atol=1e-6)
    assert tm.hittable(beats).tolist() == [engine.hittable(b) for b in oracle_beats]


@settings(max_examples=120, deadline=None)
@given(_timing_text(warps=True), st.lists(st.floats(0, 40), min_size=1, max_size=40))
def test_beat_at_inverts_seconds_at_away_from_warps(header: str, beats_list: list[float]) -> None:
    tm, _ = _maps(header)
    beats = np.array(beats_list)
    for start, end in tm.warps:
        beats = beats[(beats < start) | (beats > end)]
    np.testing.assert_allclose(tm.beat_at(tm.seconds_at(beats)), beats, rtol=0, atol=1e-6)


def test_queries_are_vectorised_and_fast() -> None:
    bpms = [(float(i), 100.0 + i % 50) for i in range(0, 2000, 2)]
    stops = [(float(i) + 0.5, 0.1) for i in range(0, 2000, 7)]
    tm = TimingMap(0.0, bpms, stops=stops)
    beats = np.linspace(0, 2000, 200_000)
    seconds = tm.seconds_at(beats)
    assert (np.diff(seconds) >= 0).all()
    np.testing.assert_allclose(tm.beat_at(seconds[::97]), beats[::97], atol=1e-6)


@pytest.mark.parametrize("stop", [-1e308, -1e300])
def test_a_negative_stop_never_repaid_warps_the_rest_of_the_chart(stop: float) -> None:
    """Issue 14: a debt so large that time never catches up (the crossing overflows) used to leave every later
    beat hittable at one instant; as StepMania's endless warp, the rest of the chart is unhittable."""
    tm = TimingMap(0.0, [(0.0, 120.0)], stops=[(2.0, stop)])
    beats = np.arange(0.0, 64.0, 0.5)
    seconds = tm.seconds_at(beats)
    assert np.isfinite(seconds).all() and (np.diff(seconds) >= 0).all()
    assert tm.hittable(beats).tolist() == [b < 2.0 for b in beats]
    assert np.isfinite(tm.beat_at(np.linspace(-1.0, 10.0, 50))).all()


def test_a_negative_bpm_lasting_to_the_end_warps_to_the_end() -> None:
    """Issue 16: StepMania's .sm loader ends such a warp at beat 99999999 (NotesLoaderSM ProcessBPMsAndStops);
    it used to be refused. Every beat from the negative BPM on is unhittable at the warp's time, and the shown
    beat jumps past them all when the warp starts."""
    tm = TimingMap(0.0, [(0.0, 120.0), (8.0, -60.0)])
    beats = np.arange(0.0, 32.0, 0.5)
    assert tm.hittable(beats).tolist() == [b < 8.0 for b in beats]
    np.testing.assert_array_equal(tm.seconds_at(beats), np.minimum(beats, 8.0) * 0.5)
    assert tm.endless_warp_from == 8.0
    assert tm.beat_at(3.999) == pytest.approx(7.998) and tm.beat_at(4.0) == tm.beat_at(100.0) == 99_999_999.0
    assert TimingMap(0.0, [(0.0, 120.0), (8.0, -60.0), (9.0, 120.0)]).endless_warp_from is None


def test_negative_delays_are_ignored_as_in_stepmania() -> None:
    plain = TimingMap(0.0, [(0.0, 120.0)])
    negative = TimingMap(0.0, [(0.0, 120.0)], delays=[(2.0, -1.0), (3.0, -1e300)])
    beats = np.arange(0.0, 16.0, 0.25)
    assert negative.delays == ()
    np.testing.assert_array_equal(negative.seconds_at(beats), plain.seconds_at(beats))
    assert negative.hittable(beats).all()


def test_a_note_at_a_warps_end_is_hittable_whatever_the_float_sum() -> None:
    """Found by the random test: 2.75 + 160/48 sums to 6.0833333333333334, just past the note at 292/48; the
    engine (exact ticks) says that note is after the warp."""
    tm, engine = _maps("#OFFSET:0.000;#BPMS:0.000=1.000;#STOPS:;#DELAYS:;#WARPS:2.750=3.333;")
    assert tm.hittable(np.array([292 / TICKS])).tolist() == [engine.hittable(Beat(292, TICKS))] == [True]
