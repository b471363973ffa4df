"""Beat analysis as real music needs it: played timing is charted (not refused), one BPM when the song has one,
tempo changes only with evidence, BPMs as round as the fit allows, the beat on the beat, a confidence."""

from __future__ import annotations

import numpy as np
import pytest

from game.audio import steady
from game.audio.beat_testset import PLAYED_NAMES, PLAYED_SIGMA_S, make_case
from game.audio.beats import analyze_beats
from game.audio.pulse import RATIOS, choose_level, tempogram
from game.audio.tempo import CHANGE_EVIDENCE, change_evidence, fit_tempo
from game.bench.autochart import beat_errors_ms


@pytest.fixture(scope="module")
def played() -> dict[str, tuple]:
    out = {}
    for name in PLAYED_NAMES:
        case = make_case(name)
        out[name] = (case, analyze_beats(case.audio))
    return out


@pytest.mark.parametrize("name", PLAYED_NAMES)
def test_played_timing_is_charted_at_one_exact_bpm(played: dict, name: str) -> None:
    """Hits scattered by 7 ms (the old analysis refused 'beats scatter by 7 ms'): one round BPM, no change, no
    stop, the grid on the beats it was played to within a millisecond."""
    case, grid = played[name]
    assert grid.rms_error > 0.8 * PLAYED_SIGMA_S  # the scatter is really there
    assert grid.bpms == ((0.0, case.bpms[0][1]),) and grid.stops == ()
    assert np.median(beat_errors_ms(case.beats, grid)) < 2.0
    report = grid.report
    assert report is not None and report.method == "steady" and not report.phase.shift
    assert 0.3 < report.confidence <= 1.0 and report.clarity == 1.0


def test_synthetic_case_reports_its_choices() -> None:
    grid = analyze_beats(make_case("drums_128").audio)
    report = grid.report
    assert report.level.factor == 1.0 and set(report.level.scores) == set(RATIOS)
    assert report.level.margin == pytest.approx(report.level.scores[1.0] - max(
        v for f, v in report.level.scores.items() if f != 1.0))
    assert report.confidence == grid.confidence > 0.5


def test_half_beat_seed_ends_on_the_beat(monkeypatch: pytest.MonkeyPatch) -> None:
    """Seeded on the off-beat, the grid moves to the beat: the hats between the beats are weaker than the kicks
    and snares on them."""
    case = make_case("played_135")
    real = steady.comb_phase
    monkeypatch.setattr(steady, "comb_phase", lambda env, fps, period, lo, hi: real(env, fps, period, lo, hi)
                        + period / 2)
    grid = analyze_beats(case.audio)
    assert grid.report.phase.shift and grid.report.phase.margin > 0.3
    assert np.median(beat_errors_ms(case.beats, grid)) < 2.0


def _beats(bpm: float, n: int, sigma: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    k = np.arange(n)
    return k, 0.5 + 60.0 / bpm * k + np.random.default_rng(seed).normal(0.0, sigma, n)


def test_scattered_beats_round_to_the_clean_bpm() -> None:
    k, t = _beats(135.0, 400, 0.003, 1)
    fit = fit_tempo(k, t)
    assert fit.bpms == (135.0,)


def test_a_few_late_beats_at_the_end_are_no_tempo_change() -> None:
    """The last hits of a song off the grid (a ritardando, a final chord) do not make a BPM change."""
    k, t = _beats(140.0, 300, 0.0015, 2)
    t[-5:] -= np.array([0.0, 0.009, 0.021, 0.013, 0.014])
    fit = fit_tempo(k, t)
    assert fit.bpms == (140.0,)


def test_a_tempo_step_in_played_beats_is_one_change_with_evidence() -> None:
    k1, t1 = _beats(120.0, 64, 0.003, 3)
    k2 = np.arange(64, 160)
    t2 = t1[-1] + 0.5 + 60.0 / 150.0 * (k2 - 64) + np.random.default_rng(4).normal(0.0, 0.003, k2.shape[0])
    k, t = np.concatenate([k1, k2]), np.concatenate([t1, t2])
    fit = fit_tempo(k, t)
    assert [round(b) for b in fit.bpms] == [120, 150] and abs(fit.starts[1] - 63) <= 1
    assert min(change_evidence(k, t, list(fit.starts[1:]))) > CHANGE_EVIDENCE


def test_tempogram_columns_are_librosas() -> None:
    import librosa

    env = np.random.default_rng(5).random(3000)
    ours = tempogram(env, 384, 16)
    theirs = librosa.feature.tempogram(onset_envelope=env, sr=22050, hop_length=256, win_length=384)
    assert np.allclose(ours, theirs[:, ::16], atol=1e-12)


def test_level_choice_margin_compares_related_tempi() -> None:
    bpms = np.array([60.0, 80.0, 120.0, 180.0, 240.0])
    strength = np.array([0.5, 0.3, 0.9, 0.2, 0.4])
    choice = choose_level([(strength, 120.0, 1.0)], bpms)
    assert choice.factor == 1.0 and choice.margin > 0.5
    flat = choose_level([(np.full(5, 0.5), 120.0, 1.0)], bpms)
    assert flat.factor == 1.0 and flat.margin < choice.margin  # the tempo prior alone
