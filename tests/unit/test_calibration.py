"""The sync calibration math: tap errors against a steady beat and the offset they propose."""

from __future__ import annotations

import numpy as np
import pytest

from game.play.sync_offset import MAX_STD_MS, MIN_TAPS, BeatTrack, propose_offset, tap_errors_ms

TRACK = BeatTrack(bpm=120.0, first_s=1.0, length_s=30.0)


def test_beats_of_a_click_track() -> None:
    beats = TRACK.beats()
    assert beats[0] == 1.0 and np.allclose(np.diff(beats), 0.5) and beats[-1] == 29.5 and beats.size == 58


def test_errors_are_measured_to_the_nearest_beat() -> None:
    errors = tap_errors_ms([1.02, 1.49, 2.0, 0.7, 29.6], TRACK.beats())
    assert np.allclose(errors, [20.0, -10.0, 0.0, -300.0, 100.0])


def test_steady_late_taps_propose_a_larger_offset() -> None:
    rng = np.random.default_rng(1)
    beats = TRACK.beats()[4:24]
    taps = beats + 0.035 + rng.normal(0.0, 0.004, beats.size)
    proposal = propose_offset(tap_errors_ms(taps, TRACK.beats()))
    assert proposal.accepted and proposal.used == beats.size and proposal.outliers == 0
    assert proposal.change_ms == pytest.approx(35.0, abs=3.0)
    assert proposal.std_ms < MAX_STD_MS


def test_outliers_beyond_three_sigma_are_dropped() -> None:
    rng = np.random.default_rng(2)
    errors = list(-20.0 + rng.normal(0.0, 3.0, 20)) + [180.0, -240.0]  # two stumbles
    proposal = propose_offset(errors)
    assert proposal.accepted and proposal.outliers == 2 and proposal.used == 20
    assert proposal.change_ms == pytest.approx(-20.0, abs=2.5)


def test_too_few_taps_are_not_accepted() -> None:
    proposal = propose_offset([10.0] * (MIN_TAPS - 1))
    assert not proposal.accepted and proposal.used == MIN_TAPS - 1 and "16" in proposal.reason
    assert not propose_offset([]).accepted


def test_uneven_taps_are_not_accepted() -> None:
    rng = np.random.default_rng(3)
    errors = rng.normal(0.0, 40.0, 40)  # a player who is not following the beat
    proposal = propose_offset(errors)
    assert not proposal.accepted and proposal.std_ms >= MAX_STD_MS and "uneven" in proposal.reason


def test_identical_taps_have_no_spread_and_are_accepted() -> None:
    proposal = propose_offset([12.0] * 16)
    assert proposal.accepted and proposal.change_ms == 12.0 and proposal.std_ms == 0.0


def test_two_clusters_of_taps_are_one_steady_player() -> None:
    """Taps quantised to two values (a coarse clock) keep both: the spread test sees them all."""
    proposal = propose_offset([20.0] * 10 + [40.0] * 9)
    assert proposal.accepted and proposal.used == 19 and proposal.outliers == 0
    assert proposal.change_ms == pytest.approx(29.47, abs=0.01)
