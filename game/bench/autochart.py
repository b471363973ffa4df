"""Autochart on real music against the human tempo map, and on the bundled songs against their composition.

Per song: the true and the found BPM (the tempo held longest), whether the tempo octave is right (the found
beat period within 3 % of the true one, beat by beat), the median and 95th-percentile error of the human
beats against the chart's beats, the BPM changes written, the analysis' confidence, the seconds
``chart_file`` took (decode, analysis, charts, writing; after one warm-up run that pays librosa's import
and numba's compilation) and whether every generated chart plays to 100 % on autoplay. Per chart: its meter
and density.

Real songs (:mod:`game.bench.realsongs`): the human grid is placed on the audio by the song's measured lag
(``grid_lag_ms``); ``raw_median_beat_ms`` is the error against the MIDI grid as written.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from game.chart.notes import NoteKind

__all__ = ["OCTAVE_TOL", "autochart_bench", "beat_errors_ms", "chart_rows", "score_autoplay"]

OCTAVE_TOL = 0.03  # the found beat period within this fraction of the true one
AUTOPLAY_FPS = 60.0


def _chart_beats(grid: Any, lo: float, hi: float) -> np.ndarray:
    """Times of the chart's whole beats covering ``[lo, hi]`` seconds (and a few beyond)."""
    shortest = 60.0 / max(v for _, v in grid.bpms)
    k = np.arange(np.floor((min(lo, -grid.offset) + grid.offset) / shortest) - 8,
                  np.ceil((hi + grid.offset) / shortest) + 8)
    return grid.time_of(k)


def beat_errors_ms(truth: np.ndarray, grid: Any) -> np.ndarray:
    """|error| (ms) of each true beat to the nearest beat of the chart's timing (stops included)."""
    chart = _chart_beats(grid, float(truth[0]), float(truth[-1]))
    idx = np.clip(np.searchsorted(chart, truth), 1, chart.shape[0] - 1)
    return 1000.0 * np.minimum(np.abs(truth - chart[idx - 1]), np.abs(truth - chart[idx]))


def _octave_ok(truth: np.ndarray, grid: Any) -> bool:
    """The chart's beat period at the true beats is the true one (median ratio within ``OCTAVE_TOL``)."""
    if truth.shape[0] < 3:
        return False
    chart = _chart_beats(grid, float(truth[0]), float(truth[-1]))
    mids = 0.5 * (truth[1:] + truth[:-1])
    i = np.clip(np.searchsorted(chart, mids), 1, chart.shape[0] - 1)
    found = chart[i] - chart[i - 1]
    ratio = float(np.median(found / np.diff(truth)))
    return abs(np.log(ratio)) < np.log1p(OCTAVE_TOL)


def _main_bpm(bpms: tuple[tuple[float, float], ...], last_beat: float) -> float:
    """The BPM held for the most beats."""
    spans = [((bpms[j + 1][0] if j + 1 < len(bpms) else last_beat) - b, v) for j, (b, v) in enumerate(bpms)]
    return float(max(spans)[1])


def score_autoplay(chart: Any) -> float:
    """Score percent of the autoplay source playing ``chart`` (100: every note W1)."""
    from game.input.autoplay import AutoplaySource
    from game.play.session import PlaySession
    from game.play.windows import TimingWindows

    session = PlaySession(chart.notes, TimingWindows.stepmania())
    source = AutoplaySource(chart.notes)
    end = float(np.max(chart.notes.end_time)) + 1.0 if len(chart.notes) else 0.0
    for now in np.arange(0.0, end, 1.0 / AUTOPLAY_FPS):
        session.feed(source.poll(float(now)))
        session.advance(float(now))
    session.advance(end + 1.0)
    return float(session.report(0)["score_percent"])


def chart_rows(song: Any) -> list[dict[str, Any]]:
    """Meter, rows, notes a second, jumps, holds, 8ths and 16ths of every chart of a loaded song."""
    out = []
    for c in song.charts:
        n = c.notes
        rows, counts = np.unique(n.row, return_counts=True)
        beats = np.unique(n.beat)
        span = float(n.time.max() - n.time.min()) if len(n) else 0.0
        frac = beats % 1.0
        out.append({"difficulty": c.difficulty, "meter": int(c.meter), "rows": int(rows.shape[0]),
                    "nps": round(rows.shape[0] / span, 2) if span > 0 else 0.0,
                    "jumps": int(np.sum(counts >= 2)), "holds": int(np.sum(n.kind == NoteKind.HOLD)),
                    "eighths": int(np.sum(np.isclose(frac, 0.5))),
                    "sixteenths": int(np.sum(np.isclose(frac % 0.5, 0.25)))})
    return out


def _measure(path: Path, name: str, which: str, truth: np.ndarray, true_bpms: tuple[tuple[float, float], ...],
             out_dir: Path, extra: dict[str, Any], raw: np.ndarray | None) -> dict[str, Any]:
    from game.chart.autochart_song import chart_file
    from game.chart.loader import load_song

    result = chart_file(path, out_dir)
    grid, report = result.grid, result.grid.report
    song = load_song(result.ssc.parent)
    errors = beat_errors_ms(truth, grid)
    true_main = _main_bpm(true_bpms, float(truth.shape[0]))
    found_main = _main_bpm(grid.bpms, float(grid.beat_numbers.max()) if grid.beat_numbers.size else 0.0)
    charts = chart_rows(song)
    scores = [score_autoplay(c) for c in song.charts]
    if raw is not None:
        extra = {**extra, "raw_median_beat_ms": round(float(np.median(beat_errors_ms(raw, grid))), 2)}
    return {"song": name, "set": which, "true_bpm": round(true_main, 4), "bpm": round(found_main, 3),
            "octave_ok": _octave_ok(truth, grid), "median_beat_ms": round(float(np.median(errors)), 2),
            "p95_beat_ms": round(float(np.percentile(errors, 95)), 2), "bpm_changes": len(grid.bpms) - 1,
            "true_bpm_changes": len(true_bpms) - 1, "bpm_error": round(abs(found_main - true_main), 4),
            "confidence": round(report.confidence, 3) if report else None,
            "octave_margin": round(report.level.margin, 3) if report else None,
            "phase_margin": round(report.phase.margin, 3) if report else None,
            "method": report.method if report else None, "seconds": round(result.seconds, 2),
            "audio_seconds": round(result.audio_seconds, 1),
            "speed": round(result.audio_seconds / result.seconds, 1) if result.seconds > 0 else None,
            "autoplay_min_pct": round(min(scores), 4) if scores else None, "charts": charts, **extra}


def _real_cases(log: Callable[[str], None]) -> tuple[list[tuple], str]:
    from game.audio.decode import load_audio
    from game.bench.realsongs import fetch_real_set, grid_lag, read_real_set

    songs, why = fetch_real_set()
    if songs is None:
        log(f"bench autochart: the real set is not available ({why}); measuring the bundled songs only")
        return [], why
    cases = []
    for real in read_real_set(songs):
        audio = load_audio(real.audio)
        lag = grid_lag(audio.samples, audio.sr, real.beats)
        truth = real.beats + lag
        truth = truth[(truth >= 0) & (truth <= audio.duration)]
        cases.append((real.audio, real.name, "real", truth, real.tempo,
                      {"grid_lag_ms": round(lag * 1000, 2), "raw_beats": real.beats}))
    return cases, ""


def _bundled_cases() -> list[tuple]:
    from game.audio.beat_bench import bundled_songs

    return [(path, name, "bundled", beats, bpms, {}) for path, name, beats, bpms in bundled_songs()]


def _warm_up() -> None:
    """Chart two short synthetic clips, one through each beat path: librosa's import and numba's compilation of
    the tracker are paid here, not by the first song measured."""
    from game.audio.beat_testset import make_case
    from game.audio.beats import analyze_beats
    from game.chart.autochart import generate_charts

    for name in ("drums_128", "tempo_step"):  # one tempo; a tempo change (librosa's tracker)
        case = make_case(name)
        generate_charts(case.audio, analyze_beats(case.audio))


def autochart_bench(log: Callable[[str], None] = print) -> tuple[list[dict[str, Any]], str]:
    """Measure autochart on the real set (fetched when absent) and the bundled songs: the records, and why the
    real set is missing ("" when it is there)."""
    real, why = _real_cases(log)
    cases = real + _bundled_cases()
    records = []
    with tempfile.TemporaryDirectory(prefix="cam2dance-autochart-bench-") as tmp:
        start = time.perf_counter()
        _warm_up()
        log(f"bench autochart: warm-up run (librosa import, numba compilation) {time.perf_counter() - start:.1f} s")
        for path, name, which, truth, tempo, extra in cases:
            raw = extra.pop("raw_beats", None)
            record = _measure(path, name, which, truth, tempo, Path(tmp) / which / name, extra, raw)
            records.append(record)
            log(f"bench autochart: {which} {name}: {record['bpm']} BPM (true {record['true_bpm']}), "
                f"median {record['median_beat_ms']} ms, confidence {record['confidence']}, {record['seconds']} s")
    return records, why
