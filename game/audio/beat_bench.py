"""Benchmark of beat analysis: run time against error for each setting (hop size, refinement on/off).

Run ``python -m game.audio.beat_bench``. Cases are the synthetic test set (exact truth) and, when
present, the bundled songs (truth from their composition). One warm-up run first pays librosa's
one-time import and numba loading, which is reported apart.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from game.audio.beat_testset import CASE_NAMES, BeatCase, make_case
from game.audio.beats import BeatSettings, analyze_beats
from game.audio.decode import AudioError
from game.paths import GENERATED_SONGS

__all__ = ["BenchRow", "beat_errors", "bench_autochart", "bundled_cases"]

SONGS_DIR = GENERATED_SONGS


@dataclass(frozen=True)
class BenchRow:
    """One setting over all cases."""

    hop: int
    refine: bool
    seconds: float
    audio_seconds: float
    median_ms: float
    p95_ms: float
    f_measure: float

    @property
    def speed(self) -> float:
        return self.audio_seconds / self.seconds if self.seconds > 0 else float("inf")


def beat_errors(truth: np.ndarray, found: np.ndarray) -> tuple[np.ndarray, float]:
    """Signed error (s) of each true beat to the nearest found beat, and mir_eval's F-measure (70 ms)."""
    import mir_eval

    found = found[(found > truth[0] - 0.07) & (found < truth[-1] + 0.07)]
    if found.size == 0:
        return np.full(truth.shape[0], np.inf), 0.0
    d = found[None, :] - truth[:, None]
    err = d[np.arange(truth.shape[0]), np.argmin(np.abs(d), axis=1)]
    return err, float(mir_eval.beat.f_measure(truth, found, 0.07))


def bundled_songs() -> list[tuple[Path, str, np.ndarray, tuple[tuple[float, float], ...]]]:
    """The bundled songs' (audio file, name, exact beats where their music plays, (beat, BPM) changes)."""
    from game.audio.compose import SONGS, beat_times, compose

    songs = []
    for spec in SONGS:
        path = SONGS_DIR / spec.folder / f"{spec.folder}.ogg"
        if not path.is_file():
            continue
        comp = compose(spec)
        beats = beat_times(spec)
        last = max(e.time for e in comp.events)
        beats = beats[(beats >= comp.events[0].time - 1e-9) & (beats <= last + 1e-9)]
        songs.append((path, spec.folder, beats, tuple((float(b), float(v)) for b, v in spec.tempo.bpms)))
    return songs


def bundled_cases() -> list[BeatCase]:
    """The bundled songs with their exact beats, restricted to where their music plays."""
    from game.audio.decode import load_audio

    return [BeatCase(name, load_audio(path), beats, bpms) for path, name, beats, bpms in bundled_songs()]


def bench_autochart(cases: Iterable[BeatCase] | None = None, hops: tuple[int, ...] = (128, 256, 512),
                    refine: tuple[bool, ...] = (True, False), out: Callable[[str], None] = print) -> list[BenchRow]:
    """Time ``analyze_beats`` for every setting over ``cases``; print and return a table."""
    cases = list(cases) if cases is not None else [make_case(n) for n in CASE_NAMES] + bundled_cases()
    start = time.perf_counter()
    analyze_beats(cases[0].audio)
    out(f"warm-up (librosa import, numba cache): {time.perf_counter() - start:.2f} s")
    rows = []
    audio_s = sum(c.audio.duration for c in cases)
    for hop in hops:
        for ref in refine:
            errs, fs, spent = [], [], 0.0
            for case in cases:
                t0 = time.perf_counter()
                try:
                    found = analyze_beats(case.audio, BeatSettings(hop=hop, refine=ref)).beats
                except AudioError:  # refused as beatless: every beat missed
                    found = np.zeros(0)
                spent += time.perf_counter() - t0
                err, f = beat_errors(case.beats, found)
                errs.append(np.abs(err))
                fs.append(f)
            e = np.minimum(np.concatenate(errs), 10.0) * 1000  # a missed beat counts as 10 s
            rows.append(BenchRow(hop, ref, spent, audio_s, float(np.median(e)), float(np.percentile(e, 95)),
                                 float(np.min(fs))))
    out(f"{len(cases)} cases, {audio_s:.0f} s of audio")
    out(f"{'hop':>5} {'refine':>6} {'time s':>7} {'x real':>7} {'median ms':>9} {'p95 ms':>8} {'min F':>6}")
    for r in rows:
        out(f"{r.hop:>5} {'on' if r.refine else 'off':>6} {r.seconds:>7.2f} {r.speed:>7.0f} {r.median_ms:>9.2f} "
            f"{r.p95_ms:>8.2f} {r.f_measure:>6.3f}")
    return rows


if __name__ == "__main__":
    bench_autochart()
