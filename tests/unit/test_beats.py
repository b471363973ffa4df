"""Beat tracking on audio whose every beat is known: the synthetic test set and the bundled songs."""

from __future__ import annotations

import numpy as np
import pytest

from game.audio.beat_bench import beat_errors, bundled_cases
from game.audio.beat_testset import CASE_NAMES, make_case
from game.audio.beats import BeatGrid, BeatSettings, analyze_beats
from game.audio.tempo import fit_tempo, number_beats


@pytest.fixture(scope="module")
def analysed() -> dict[str, tuple]:
    """Every synthetic case with its analysis (made once: ~0.5 s a case once librosa is loaded)."""
    out = {}
    for name in CASE_NAMES:
        case = make_case(name)
        out[name] = (case, analyze_beats(case.audio))
    return out


def _bpm_error_per_beat(truth: np.ndarray, grid: BeatGrid) -> float:
    """Largest difference between the true and the found tempo, beat by beat (BPM)."""
    found = grid.beats
    idx = np.argmin(np.abs(found[None, :] - truth[:, None]), axis=1)
    ok = np.diff(idx) == 1
    true_bpm = 60.0 / np.diff(truth)[ok]
    found_bpm = 60.0 / np.diff(found[idx])[ok]
    return float(np.max(np.abs(true_bpm - found_bpm)))


@pytest.mark.parametrize("name", CASE_NAMES)
def test_synthetic_beats_are_exact(analysed: dict, name: str) -> None:
    case, grid = analysed[name]
    err, f = beat_errors(case.beats, grid.beats)
    assert f == 1.0
    assert np.max(np.abs(err)) < 0.005
    assert np.median(np.abs(err)) < 0.002
    assert _bpm_error_per_beat(case.beats, grid) < 0.05


@pytest.mark.parametrize("name", CASE_NAMES)
def test_chart_timing_puts_every_beat_on_the_music(analysed: dict, name: str) -> None:
    """#OFFSET and #BPMS as written (3 decimals) give every true beat its time within 2 ms, and the
    BPM changes on the true beats (beat 0 is the first beat of the music, a downbeat)."""
    case, grid = analysed[name]
    written = BeatGrid(round(grid.offset, 3), tuple((b, round(v, 3)) for b, v in grid.bpms), grid.stops,
                       grid.beats, grid.beat_numbers, grid.strength, grid.rms_error)
    assert np.max(np.abs(written.time_of(np.arange(case.beats.shape[0], dtype=float)) - case.beats)) < 0.002
    assert [b for b, _ in grid.bpms] == [b for b, _ in case.bpms]
    assert np.allclose([v for _, v in grid.bpms], [v for _, v in case.bpms], atol=0.05)


@pytest.mark.parametrize("name", ["clicks_120", "drums_90", "drums_128", "drums_174", "silent_start"])
def test_steady_tempo_is_one_exact_bpm(analysed: dict, name: str) -> None:
    case, grid = analysed[name]
    assert len(grid.bpms) == 1 and abs(grid.bpms[0][1] - case.bpms[0][1]) < 0.05
    assert grid.stops == ()


def test_tempo_step_is_one_bpm_change_at_the_right_time(analysed: dict) -> None:
    case, grid = analysed["tempo_step"]
    assert [round(v, 2) for _, v in grid.bpms] == [120.0, 150.0]
    change_time = float(grid.time_of(grid.bpms[1][0]))
    assert abs(change_time - case.beats[24]) < 0.005


def test_tempo_ramp_becomes_rising_bpm_segments(analysed: dict) -> None:
    case, grid = analysed["tempo_ramp"]
    values = [v for _, v in grid.bpms]
    assert len(values) >= 8 and values == sorted(values)
    assert abs(values[0] - 110) < 0.05 and abs(values[-1] - 140) < 0.05


def test_beat_zero_lands_on_the_music(analysed: dict) -> None:
    """#OFFSET puts a chart beat on the first beat after 6 s of silence, to the millisecond."""
    case, grid = analysed["silent_start"]
    first = float(grid.time_of(grid.beat_numbers[0]))
    assert abs(first - case.beats[0]) < 0.002
    assert np.all(np.abs(grid.time_of(grid.beat_numbers) - grid.beats) < 1e-9)


def test_refinement_removes_librosa_lag(analysed: dict) -> None:
    """Without attack alignment the beats lag by 20-35 ms; with it the median error is below 1 ms."""
    case, refined = analysed["drums_128"]
    raw = analyze_beats(case.audio, BeatSettings(refine=False))
    lag = np.median(beat_errors(case.beats, raw.beats)[0])
    assert 0.015 < lag < 0.045
    assert abs(np.median(beat_errors(case.beats, refined.beats)[0])) < 0.001


@pytest.fixture(scope="module")
def bundled() -> dict[str, tuple]:
    cases = bundled_cases()
    if not cases:
        pytest.skip("bundled songs not built")
    return {c.name: (c, analyze_beats(c.audio)) for c in cases}


@pytest.mark.parametrize("name", ["NeonArcade", "NightCircuit"])
def test_bundled_songs_beats_are_exact(bundled: dict, name: str) -> None:
    case, grid = bundled[name]
    err, f = beat_errors(case.beats, grid.beats)
    assert f == 1.0 and np.max(np.abs(err)) < 0.005 and np.median(np.abs(err)) < 0.002
    assert len(grid.bpms) == 1 and abs(grid.bpms[0][1] - case.bpms[0][1]) < 0.05
    assert abs(-grid.offset - float(grid.time_of(0.0))) < 1e-9


def test_gear_shift_tempo_change_and_stops_are_found(bundled: dict) -> None:
    """120 -> 160 BPM at beat 72 and a one-beat stop before each entry: the .ssc timing of the song itself.

    The stop at beat 70 sits right before the change, so beats alone allow a change at 70 as well;
    the snare fill at the old tempo decides (game.audio.knots)."""
    case, grid = bundled["GearShift"]
    assert [(b, round(v, 2)) for b, v in grid.bpms] == [(0.0, 120.0), (72.0, 160.0)]
    assert grid.stops == ((70.0, 0.5), (118.0, 0.375))
    assert abs(grid.offset - (-0.3)) < 0.001
    err, f = beat_errors(case.beats, grid.beats)
    assert f == 1.0 and np.max(np.abs(err)) < 0.005 and np.median(np.abs(err)) < 0.002


def test_number_beats_counts_missed_beats_and_drops_strays() -> None:
    t = 0.5 * np.arange(40)
    t = np.delete(t, [10, 11, 25])  # missed beats
    t = np.sort(np.append(t, 7.23))  # a stray beat
    k, keep = number_beats(t)
    assert not keep[np.searchsorted(t, 7.23)]
    assert keep.sum() >= 30  # beats next to a gap may be dropped too: the grid re-measures them
    assert np.array_equal(k[keep], np.round(t[keep] / 0.5).astype(int))
    fit = fit_tempo(k[keep], t[keep])
    assert fit.bpms == (120.0,) and abs(fit.t0) < 1e-9
