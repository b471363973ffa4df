"""The synthesizer and composer: deterministic, unclipped, pitched right, and timed exactly."""

from __future__ import annotations

import io
from fractions import Fraction

import numpy as np
import pytest
import soundfile as sf
from simfile.notes import NoteData, NoteType
from simfile.ssc import SSCSimfile
from simfile.timing import TimingData
from simfile.timing.engine import TimingEngine

from game.audio import compose as C
from game.audio.synth import PEAK, SAMPLE_RATE, DrumKit, Tone, adsr, midi_to_hz, render, voice_sound
from game.content.songs import DEFAULT_OUT_DIR, encode_ogg

SR = SAMPLE_RATE


def onset(audio: np.ndarray, t: float) -> tuple[float, float]:
    """Where the attack near ``t`` starts (seconds from ``t``) and how much the energy jumps there.

    Energy of the first difference (high frequencies weigh more, so a bass note's attack shows over
    a booming kick's tail), smoothed over 0.5 ms; the onset is the first crossing of the geometric
    mean between the level just before ``t`` and the peak just after.
    """
    i = int(round(t * SR))
    w = int(0.02 * SR)  # look at 20 ms either side only
    piece = audio[i - w - 1: i + w].astype(np.float64)
    env = np.convolve(np.diff(piece) ** 2, np.ones(22) / 22, mode="same")  # env[w] is at t
    before = env[w - int(0.015 * SR): w - int(0.004 * SR)].mean() + 1e-12
    after = env[w: w + int(0.010 * SR)].max()
    start = w - int(0.004 * SR)
    above = np.nonzero(env[start: w + int(0.010 * SR)] > np.sqrt(before * after))[0]
    if not above.size:
        return float("inf"), after / before
    return (start + above[0] - w) / SR, after / before


@pytest.fixture(scope="module")
def rendered() -> dict[str, tuple[C.Composition, np.ndarray]]:
    return {spec.folder: (c := C.compose(spec), C.render_composition(c)) for spec in C.SONGS}


def test_midi_to_hz() -> None:
    assert midi_to_hz(69) == 440.0
    assert midi_to_hz(57) == pytest.approx(220.0)


def test_adsr_shape() -> None:
    env = adsr(SR, SR, attack=0.01, decay=0.05, sustain=0.5, release=0.05, gate=0.5)
    assert env[0] == 0.0
    assert env[int(0.01 * SR)] == pytest.approx(1.0, abs=1e-3)  # top of the attack
    assert env[int(0.4 * SR)] == pytest.approx(0.5, abs=1e-3)  # sustained while held
    assert env[-1] < 1e-3  # released
    assert np.max(np.abs(np.diff(env))) < 0.01  # continuous: no clicks at the joints


@pytest.mark.parametrize(("voice", "pitch"), [("bass", 33), ("bass", 45), ("lead", 72), ("pad", 60)])
def test_pitched_voices_sound_their_note(voice: str, pitch: int) -> None:
    sound = voice_sound(Tone(voice, 0.0, 1.0, pitch), DrumKit.create(1))
    spectrum = np.abs(np.fft.rfft(sound[: SR // 2] * np.hanning(SR // 2)))
    freqs = np.fft.rfftfreq(SR // 2, 1 / SR)
    f0 = midi_to_hz(pitch)
    # The strongest partial is the fundamental or a harmonic of it: the note is in tune.
    peak = freqs[np.argmax(spectrum)]
    assert abs(peak / f0 - round(peak / f0)) < 0.03 and round(peak / f0) >= 1


def test_drum_kit_is_deterministic_per_seed() -> None:
    a, b, c = DrumKit.create(7), DrumKit.create(7), DrumKit.create(8)
    names = ("kick", "snare", "hat", "open_hat", "crash")
    assert all(np.array_equal(getattr(a, n), getattr(b, n)) for n in names)
    assert not np.array_equal(a.snare, c.snare)
    # Every drum hits at once: its loudest moment is within 3 ms of its start.
    for name in ("kick", "snare", "hat"):
        assert np.argmax(np.abs(getattr(a, name))) < 0.003 * SR


def test_render_is_deterministic_normalised_and_cut() -> None:
    tones = [Tone("kick", 0.1), Tone("bass", 0.1, 0.5, 40), Tone("lead", 0.3, 0.4, 76, cut=0.5),
             Tone("crash", 0.6)]
    a, b = render(tones, 1.5, seed=3), render(tones, 1.5, seed=3)
    assert a.dtype == np.float32 and a.shape == (int(1.5 * SR),)
    assert np.array_equal(a, b)
    assert np.max(np.abs(a)) == pytest.approx(PEAK, rel=1e-6)
    cut_only = render([Tone("lead", 0.0, 1.0, 76, cut=0.25)], 1.0, seed=3)
    assert np.all(cut_only[int(0.26 * SR):] == 0.0)
    with pytest.raises(ValueError, match="unknown voice"):
        render([Tone("theremin", 0.0)], 0.5, seed=3)


def test_tempo_map_with_bpm_change_and_stops() -> None:
    f = Fraction
    tempo = C.TempoMap(((f(0), f(120)), (f(8), f(160))), ((f(4), f(1, 2)), (f(10), f(3, 8))), lead_in=f(1, 4))
    assert tempo.time_at(Fraction(0)) == 0.25
    assert tempo.time_at(Fraction(4)) == 0.25 + 2.0  # a note on the stop is hit when the stop starts
    assert tempo.time_at(Fraction(9, 2)) == 0.25 + 2.0 + 0.5 + 0.25
    assert tempo.time_at(Fraction(10)) == 0.25 + 4.0 + 0.5 + 2 * 0.375
    assert tempo.time_at(Fraction(11)) == 0.25 + 4.0 + 0.5 + 3 * 0.375 + 0.375
    assert tempo.time_at(Fraction(-1)) == 0.25 - 0.5
    with pytest.raises(ValueError, match="beat 0"):
        C.TempoMap(((Fraction(1), Fraction(120)),))
    with pytest.raises(ValueError, match="milliseconds"):
        C.TempoMap(((Fraction(0), Fraction(1, 3)),))


def test_songs_are_described_as_asked() -> None:
    assert len(C.SONGS) == 3
    bpms = [{float(v) for _, v in s.tempo.bpms} for s in C.SONGS]
    assert bpms[0] == {128.0} and bpms[1] == {150.0}
    assert len(bpms[2]) == 2 and C.SONGS[2].tempo.stops
    for spec in C.SONGS:
        parts = {e.part for e in C.compose(spec).events}
        assert {"kick", "snare", "bass", "lead"} <= parts
        times = C.beat_times(spec)
        assert times[0] == float(spec.tempo.lead_in) <= 0.5
        assert np.all(np.diff(times) > 0)
    assert C.song_spec("GearShift") is C.SONGS[2]
    with pytest.raises(KeyError, match="Nope"):
        C.song_spec("Nope")


def test_songs_length_intro_and_level(rendered: dict) -> None:
    for comp, audio in rendered.values():
        assert 60.0 <= audio.shape[0] / SR <= 100.0
        lead_in = int(round(comp.spec.tempo.time_at(Fraction(0)) * SR))
        assert not np.any(audio[:lead_in]), "silence before beat 0"
        assert np.max(np.abs(audio[lead_in: lead_in + int(0.003 * SR)])) > 0.1, "an attack right on beat 0"
        assert np.max(np.abs(audio)) <= PEAK + 1e-6  # normalised, no clipping
        assert np.sqrt(np.mean(audio.astype(np.float64) ** 2)) > 0.08  # and not timidly quiet


def test_every_event_on_the_eighth_grid_has_an_attack(rendered: dict) -> None:
    for comp, audio in rendered.values():
        times = {e.beat: e.time for e in comp.events
                 if e.part in ("kick", "snare", "bass", "lead") and e.beat % Fraction(1, 2) == 0}
        for beat, t in times.items():
            shift, jump = onset(audio, t)
            where = f"{comp.spec.folder} beat {beat}: {shift * 1e3:.2f} ms, x{jump:.1f}"
            assert abs(shift) <= 0.002 and jump > 3.0, where


def test_the_music_really_stops(rendered: dict) -> None:
    comp, audio = rendered["GearShift"]
    for beat, seconds in comp.spec.tempo.stops:
        start = comp.spec.tempo.time_at(beat)
        inside = audio[int((start + 0.15) * SR): int((start + float(seconds)) * SR) - 2]
        assert np.max(np.abs(inside)) < 1e-6, f"sound during the stop at beat {beat}"
        assert not any(e.beat < beat < e.end_beat for e in comp.events), "nothing sustains through a stop"
        resumed = audio[int((start + float(seconds)) * SR): int((start + float(seconds) + 0.4) * SR)]
        assert np.max(np.abs(resumed)) > 0.1


def test_ogg_encoding_is_byte_deterministic_and_lossless_in_time() -> None:
    audio = render([Tone("kick", 0.05), Tone("lead", 0.3, 1.0, 72)], 3.0, seed=5)
    a, b = encode_ogg(audio, serial=42), encode_ogg(audio, serial=42)
    assert a == b  # libsndfile's random stream serial is replaced: same audio, same bytes
    decoded, sr = sf.read(io.BytesIO(a), dtype="float32")
    assert sr == SR and decoded.shape == audio.shape  # every page's checksum is valid (none dropped)
    assert np.max(np.abs(decoded)) < 1.0
    assert onset(decoded, 0.05)[0] == pytest.approx(0.0, abs=0.004)


@pytest.mark.parametrize("folder", [s.folder for s in C.SONGS])
def test_bundled_audio_attacks_at_every_step_of_every_chart(folder: str) -> None:
    """Through the real files: the .ssc read by simfile's TimingEngine, the OGG decoded by libsndfile."""
    ssc = DEFAULT_OUT_DIR / folder / f"{folder}.ssc"
    sm = SSCSimfile(string=ssc.read_text(encoding="utf-8"))
    audio, sr = sf.read(ssc.parent / sm.music, dtype="float32")
    assert sr == SR and audio.ndim == 1
    assert np.max(np.abs(audio)) < 1.0, "decoded audio does not clip"
    times = set()
    for chart in sm.charts:
        engine = TimingEngine(TimingData(sm, chart))
        steps = [n for n in NoteData(chart) if n.note_type in (NoteType.TAP, NoteType.HOLD_HEAD)]
        times |= {engine.time_at(n.beat) for n in steps}
    for t in sorted(times):
        shift, jump = onset(audio, t)
        # Vorbis pre-echo moves an attack's start up to ~4 ms early; 5 ms is still "on the beat".
        assert abs(shift) <= 0.005 and jump > 3.0, f"{folder} at {t:.4f} s: {shift * 1e3:.2f} ms, x{jump:.1f}"
