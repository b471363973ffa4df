"""A small deterministic numpy synthesizer: drums, bass, lead and pad voices, and a mixer.

Every sound is a pure function of its parameters and a seed, so a song renders to the
same samples on every run. Voices are built from whole-array numpy operations (phase
accumulation, PolyBLEP oscillators, IIR filters from scipy) so a song takes seconds.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from scipy import signal

__all__ = [
    "DRUM_VOICES",
    "PITCHED_VOICES",
    "SAMPLE_RATE",
    "DrumKit",
    "Tone",
    "adsr",
    "midi_to_hz",
    "render",
    "voice_sound",
]

SAMPLE_RATE = 44100
DRUM_VOICES = ("kick", "snare", "hat", "open_hat", "crash")
PITCHED_VOICES = ("bass", "lead", "pad")
PEAK = 10 ** (-1.0 / 20)  # normalise the mix to -1 dBFS: headroom for the lossy encoder's overshoot
CUT_RAMP_S = 0.004  # a cut sound fades over this long instead of clicking

# Mix levels (linear) per voice, chosen by ear: drums forward, pad underneath.
VOICE_GAIN = MappingProxyType({
    "kick": 0.8, "snare": 0.85, "hat": 0.4, "open_hat": 0.32, "crash": 0.35,
    "bass": 1.2, "lead": 0.5, "pad": 0.14,
})


@dataclass(frozen=True)
class Tone:
    """One sound to place in the mix.

    ``start`` and ``duration`` (how long the key is held) are seconds; drums ignore
    ``duration``. ``cut`` silences the sound from that time on (the music stops there),
    ``None`` lets it ring out.
    """

    voice: str
    start: float
    duration: float = 0.0
    pitch: float = 0.0  # MIDI note number, pitched voices only
    velocity: float = 1.0
    cut: float | None = None


def midi_to_hz(pitch: float) -> float:
    """Equal-tempered frequency of a MIDI note number (A4 = 69 = 440 Hz)."""
    return 440.0 * 2.0 ** ((pitch - 69.0) / 12.0)


def adsr(n: int, sr: int, attack: float, decay: float, sustain: float, release: float,
         gate: float) -> np.ndarray:
    """An attack-decay-sustain-release envelope of ``n`` samples; the key is held ``gate`` seconds.

    The attack is linear, decay and release exponential (time constants in seconds),
    and the curve is continuous at every joint.
    """
    t = np.arange(n) / sr
    env = np.empty(n)
    na = min(n, int(attack * sr))
    env[:na] = t[:na] / attack
    env[na:] = sustain + (1.0 - sustain) * np.exp(-(t[na:] - attack) / decay)
    ng = min(n, int(gate * sr))
    env[ng:] *= np.exp(-(t[ng:] - gate) / release)
    return env


def _phase(freq: np.ndarray | float, n: int, sr: int,
           offset: float = 0.0) -> tuple[np.ndarray, np.ndarray | float]:
    """Phase in cycles (0..1) of an oscillator, and its per-sample increment (array if ``freq`` varies)."""
    if np.ndim(freq) == 0:
        inc: np.ndarray | float = float(freq) / sr
        p = np.arange(1, n + 1) * inc + offset
    else:
        inc = np.asarray(freq, dtype=np.float64) / sr
        p = np.cumsum(inc) + offset
    p -= np.floor(p)
    return p, inc


def _saw(freq: np.ndarray | float, n: int, sr: int, offset: float = 0.0) -> np.ndarray:
    """A band-limited sawtooth (-1..1): the naive ramp with PolyBLEP corrections at each wrap."""
    p, dt = _phase(freq, n, sr, offset)
    y = 2.0 * p - 1.0
    lo = p < dt  # just after a wrap
    x = p[lo] / (dt[lo] if np.ndim(dt) else dt)
    y[lo] -= x + x - x * x - 1.0
    hi = p > 1.0 - dt  # just before a wrap
    x = (p[hi] - 1.0) / (dt[hi] if np.ndim(dt) else dt)
    y[hi] -= x * x + x + x + 1.0
    return y


def _sine(freq: np.ndarray | float, n: int, sr: int) -> np.ndarray:
    p, _ = _phase(freq, n, sr)
    return np.sin(2.0 * np.pi * p)


def _lowpass(x: np.ndarray, cutoff: float, sr: int, order: int = 2) -> np.ndarray:
    b, a = signal.butter(order, min(cutoff, 0.45 * sr), btype="low", fs=sr)
    return signal.lfilter(b, a, x)


def _highpass(x: np.ndarray, cutoff: float, sr: int, order: int = 2) -> np.ndarray:
    b, a = signal.butter(order, cutoff, btype="high", fs=sr)
    return signal.lfilter(b, a, x)


def _decay(n: int, sr: int, tau: float) -> np.ndarray:
    return np.exp(-np.arange(n) / (sr * tau))


@dataclass(frozen=True)
class DrumKit:
    """One-shot drum samples made once per song from its seed (a drum machine's ROM)."""

    kick: np.ndarray
    snare: np.ndarray
    hat: np.ndarray
    open_hat: np.ndarray
    crash: np.ndarray

    @staticmethod
    def create(seed: int, sr: int = SAMPLE_RATE) -> DrumKit:
        """Synthesize the kit; the seed only picks the noise, so every kit sounds alike."""
        rng = np.random.default_rng([seed, 0xD5])

        def noise(seconds: float) -> np.ndarray:
            return rng.standard_normal(int(seconds * sr))

        n = int(0.45 * sr)
        t = np.arange(n) / sr
        # Kick: a sine swept from ~160 Hz down to 48 Hz, plus a 3 ms click for the attack.
        sweep = 48.0 + 115.0 * np.exp(-t / 0.035)
        body = np.sin(2.0 * np.pi * np.cumsum(sweep) / sr + 0.5 * np.pi) * _decay(n, sr, 0.16)
        click = np.zeros(n)
        click[: int(0.003 * sr)] = _highpass(noise(0.003), 1500.0, sr) * 0.5
        kick = np.tanh(1.6 * (body + click)) * np.clip(np.arange(n) / (0.001 * sr), 0.0, 1.0)  # 1 ms fade-in

        n = int(0.3 * sr)
        tone = (np.sin(2.0 * np.pi * 185.0 * np.arange(n) / sr)
                + 0.5 * np.sin(2.0 * np.pi * 330.0 * np.arange(n) / sr)) * _decay(n, sr, 0.045)
        rattle = _lowpass(_highpass(noise(0.3), 1800.0, sr), 9000.0, sr) * _decay(n, sr, 0.07)
        snare = 0.55 * tone + 0.9 * rattle

        hat = _highpass(noise(0.09), 7000.0, sr, 4) * _decay(int(0.09 * sr), sr, 0.018)
        open_hat = _highpass(noise(0.4), 6500.0, sr, 4) * _decay(int(0.4 * sr), sr, 0.09)
        crash = _highpass(noise(1.6), 3500.0, sr, 2) * _decay(int(1.6 * sr), sr, 0.45)
        return DrumKit(*(s / np.max(np.abs(s)) for s in (kick, snare, hat, open_hat, crash)))


def _bass(freq: float, gate: float, sr: int) -> np.ndarray:
    """A plucky saw-plus-sub bass: the filter opens at the attack and closes within ~0.1 s."""
    n = int((gate + 0.25) * sr)
    osc = 0.7 * _saw(freq, n, sr) + 0.6 * _sine(freq, n, sr)
    dark = _lowpass(osc, 260.0, sr)
    bright = _lowpass(osc, 2400.0, sr)
    sweep = _decay(n, sr, 0.06)  # a filter envelope done as a crossfade: vectorised, no per-sample IIR
    env = adsr(n, sr, 0.002, 0.18, 0.7, 0.04, gate)
    return (dark + (bright - dark) * sweep) * env


def _lead(freq: float, gate: float, sr: int) -> np.ndarray:
    """Two detuned saws and a pulse, with a delayed vibrato: a classic synth lead."""
    n = int((gate + 0.5) * sr)
    t = np.arange(n) / sr
    depth = 0.12 * np.clip((t - 0.25) / 0.3, 0.0, 1.0)  # vibrato fades in on long notes only
    f = freq * 2.0 ** (depth * np.sin(2.0 * np.pi * 5.5 * t) / 12.0)
    saws = _saw(f * 1.004, n, sr) + _saw(f * 0.996, n, sr)
    pulse = _saw(f, n, sr) - _saw(f, n, sr, 0.5)  # two saws half a cycle apart make a square
    tone = _lowpass(0.5 * saws + 0.4 * pulse, 3800.0, sr)
    return tone * adsr(n, sr, 0.004, 0.2, 0.65, 0.12, gate)


def _pad(freq: float, gate: float, sr: int) -> np.ndarray:
    """A slow, dark detuned-saw pad for chords."""
    n = int((gate + 0.6) * sr)
    tone = _lowpass(_saw(freq * 1.006, n, sr) + _saw(freq * 0.994, n, sr), 1400.0, sr)
    return tone * adsr(n, sr, 0.25, 1.0, 0.8, 0.25, gate)


_PITCHED = MappingProxyType({"bass": _bass, "lead": _lead, "pad": _pad})


def voice_sound(tone: Tone, kit: DrumKit, sr: int = SAMPLE_RATE) -> np.ndarray:
    """The samples of one tone before mixing (velocity applied, not the voice's mix gain)."""
    if tone.voice in DRUM_VOICES:
        return getattr(kit, tone.voice) * tone.velocity
    if tone.voice in _PITCHED:
        return _PITCHED[tone.voice](midi_to_hz(tone.pitch), tone.duration, sr) * tone.velocity
    raise ValueError(f"unknown voice {tone.voice!r}; expected one of {DRUM_VOICES + PITCHED_VOICES}")


def _place(bus: np.ndarray, sound: np.ndarray, start: int, cut: int | None, ramp: int) -> None:
    """Add ``sound`` into ``bus`` from sample ``start``; from ``cut`` on it fades out over ``ramp``."""
    end = min(bus.shape[0], start + sound.shape[0])
    if cut is not None:
        end = min(end, cut + ramp)
    if end <= start:
        return
    piece = sound[: end - start].copy()
    if cut is not None and cut < end:
        k = max(cut - start, 0)
        fade = np.clip(1.0 - (np.arange(k, end - start) - (cut - start)) / ramp, 0.0, 1.0)
        piece[k:] *= fade
    bus[start:end] += piece


def render(tones: Iterable[Tone], length_s: float, seed: int, sr: int = SAMPLE_RATE) -> np.ndarray:
    """Mix ``tones`` into a mono float32 track of ``length_s`` seconds, peak-normalised to -1 dBFS."""
    kit = DrumKit.create(seed, sr)
    mix = np.zeros(int(round(length_s * sr)), dtype=np.float64)
    ramp = max(int(CUT_RAMP_S * sr), 1)
    for tone in tones:
        sound = voice_sound(tone, kit, sr) * VOICE_GAIN[tone.voice]
        cut = None if tone.cut is None else int(round(tone.cut * sr))
        _place(mix, sound, int(round(tone.start * sr)), cut, ramp)
    peak = float(np.max(np.abs(mix))) if mix.size else 0.0
    if peak > 0.0:
        mix *= PEAK / peak
    return mix.astype(np.float32)
