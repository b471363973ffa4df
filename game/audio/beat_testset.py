"""A beat-tracking test set made by our synthesizer: every beat time is known exactly.

Clicks, drum patterns at 90, 128 and 174 BPM, a tempo step, a tempo ramp and a song that starts
after seconds of silence. Each case is short (about 20 s) so tests and benchmarks stay quick.

``PLAYED_NAMES`` are played as a person plays: every hit off the grid by a few milliseconds (normal,
``PLAYED_SIGMA_S``) and at its own loudness, over a steady tempo; the truth is the grid they were played to.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from game.audio.compose import DrumPattern, Section, SongSpec, TempoMap, beat_times, compose, render_composition
from game.audio.decode import Audio
from game.audio.synth import SAMPLE_RATE, Tone, render

__all__ = ["BeatCase", "CASE_NAMES", "PLAYED_NAMES", "PLAYED_SIGMA_S", "make_case", "make_cases"]

F = Fraction
_HATS = "x.x.x.x.x.x.x.x."
_ROCK = DrumPattern("x.....x...x.....", "....x.......x...", _HATS)
_FOUR = DrumPattern("x...x...x...x...", "....x.......x...", "x...x...x...x...", "..x...x...x...x.")
_DNB = DrumPattern("x.........x.....", "....x..o.o..x...", _HATS)
CASE_NAMES = ("clicks_120", "drums_90", "drums_128", "drums_174", "tempo_step", "tempo_ramp", "silent_start")
PLAYED_NAMES = ("played_135", "played_97")
PLAYED_SIGMA_S = 0.007


@dataclass(frozen=True)
class BeatCase:
    """One synthetic song: its audio, its true beat times and its true ``(beat, bpm)`` changes."""

    name: str
    audio: Audio
    beats: np.ndarray
    bpms: tuple[tuple[float, float], ...]


def _song(name: str, tempo: TempoMap, drums: DrumPattern, bars: int) -> BeatCase:
    sections = (Section("a", bars, (0, 5, 3, 4), drums, "R-.R..R-R-.R..5-"),)
    spec = SongSpec(name, name, "test", 7, tempo, 45, (0, 2, 4, 5, 7, 9, 11), sections, "a")
    comp = compose(spec)
    audio = Audio(render_composition(comp), SAMPLE_RATE)
    return BeatCase(name, audio, beat_times(spec)[: comp.total_beats],
                    tuple((float(b), float(v)) for b, v in tempo.bpms))


def _clicks(bpm: int, beats: int, lead_in: float) -> BeatCase:
    times = lead_in + 60.0 / bpm * np.arange(beats)
    tones = [Tone("hat", float(t), velocity=1.0 if i % 4 == 0 else 0.7) for i, t in enumerate(times)]
    audio = Audio(render(tones, float(times[-1]) + 1.0, seed=3), SAMPLE_RATE)
    return BeatCase(f"clicks_{bpm}", audio, times, ((0.0, float(bpm)),))


def _played(bpm: float, seconds: float, seed: int) -> BeatCase:
    """A rock beat with a bass line, every hit off the grid by ``PLAYED_SIGMA_S`` (normal) and at its own loudness:
    kick on 1 and 3, snare on 2 and 4, hats on the 8ths, a bass note held on each beat."""
    rng = np.random.default_rng(seed)
    period = 60.0 / bpm
    lead_in = 0.4
    beats = lead_in + period * np.arange(int((seconds - lead_in) / period))
    tones = []
    for i, t in enumerate(beats.tolist()):
        def hit(voice: str, at: float, loud: float, length: float = 0.0, pitch: float = 0.0) -> None:
            tones.append(Tone(voice, max(0.0, at + float(rng.normal(0.0, PLAYED_SIGMA_S))), length, pitch,
                              float(np.clip(loud * rng.uniform(0.8, 1.0), 0.1, 1.0))))
        hit("kick" if i % 2 == 0 else "snare", t, 1.0)
        hit("hat", t, 0.7)
        hit("hat", t + period / 2, 0.5)
        hit("bass", t, 0.8, 0.9 * period, (36, 36, 43, 41)[(i // 4) % 4])
    audio = Audio(render(tones, float(beats[-1]) + 1.5, seed=seed), SAMPLE_RATE)
    return BeatCase(f"played_{bpm:g}", audio, beats, ((0.0, float(bpm)),))


def make_case(name: str) -> BeatCase:
    """The test case called ``name`` (one of ``CASE_NAMES`` or ``PLAYED_NAMES``)."""
    if name == "clicks_120":
        return _clicks(120, 40, 0.5)
    if name == "drums_90":
        return _song(name, TempoMap(((F(0), F(90)),), lead_in=F(1, 5)), _ROCK, 8)
    if name == "drums_128":
        return _song(name, TempoMap(((F(0), F(128)),), lead_in=F(1, 4)), _FOUR, 12)
    if name == "drums_174":
        return _song(name, TempoMap(((F(0), F(174)),), lead_in=F(3, 10)), _DNB, 16)
    if name == "tempo_step":
        return _song(name, TempoMap(((F(0), F(120)), (F(24), F(150))), lead_in=F(1, 5)), _ROCK, 14)
    if name == "tempo_ramp":  # +2 BPM every bar: 110 to 140
        ramp = tuple((F(4 * i), F(110 + 2 * i)) for i in range(16))
        return _song(name, TempoMap(ramp, lead_in=F(1, 4)), _FOUR, 16)
    if name == "silent_start":
        return _song(name, TempoMap(((F(0), F(140)),), lead_in=F(6)), _FOUR, 8)
    if name == "played_135":
        return _played(135.0, 60.0, 11)
    if name == "played_97":
        return _played(97.0, 60.0, 12)
    raise KeyError(f"no beat test case {name!r}; known: {CASE_NAMES + PLAYED_NAMES}")


def make_cases(names: tuple[str, ...] = CASE_NAMES) -> list[BeatCase]:
    """Several test cases, in order."""
    return [make_case(n) for n in names]
