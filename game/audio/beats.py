"""Beat tracking for charts: librosa's tracker as a base, then a grid accurate to the millisecond.

1. librosa's dynamic-programming tracker on its onset envelope, with a time-varying tempo whose
   prior is the chart range (``BPM_RANGE``): candidate beats, 20-35 ms late.
2. Each candidate moves to the start of the strongest attack just before it (:mod:`onsets`).
3. Beats are numbered (missed ones counted), the tempo octave is put into ``BPM_RANGE`` (of the
   octaves in range, the one nearest librosa's usual tempo estimate), and the grid is fitted in
   segments (:mod:`tempo`).
4. Every grid beat is measured again in a narrow window and the grid refitted, so beats librosa
   skipped count too; a tempo change the beats cannot place is placed by the notes around it
   (:mod:`knots`); whole silent beats inside the music become stops.
5. Beat 0 is put on a downbeat (the bar phase with the most low-frequency attack).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from game.audio.decode import Audio, AudioError
from game.audio.knots import settle_knots
from game.audio.onsets import ANALYSIS_SR, attack_times, onset_envelope
from game.audio.tempo import TempoFit, fit_tempo, grid_times, number_beats

__all__ = ["BPM_RANGE", "BeatGrid", "BeatSettings", "analyze_beats"]

BPM_RANGE = (90.0, 220.0)  # where dance charts sit; the tempo octave is chosen into it
MIN_BEATS = 8
GROW_ROUNDS = 8  # grid measurements at most (they stop once no beat is added)
MAX_SCATTER_S = 0.006  # measured beats scattering more than this around the grid: no steady beat
MIN_COVERAGE = 0.25  # the grid must span at least this share of the file
REFERENCE_S = float(__import__("os").environ.get("REF", "12"))
STEADY_S = float(__import__("os").environ.get("STEADY", "4"))
FOLD_RATIOS = eval(__import__("os").environ.get("FOLD", "(0.5, 2 / 3, 1.0, 1.5, 2.0)"))
SILENT_DB = -45.0  # a beat window this far below the song's RMS is silent (a stop or a break)
FIRST_BEAT_BIAS = 1.3  # the downbeat evidence must beat the first music beat's phase by this factor
MAX_STOP_BEATS = 4  # longer silences inside the music are left as silent beats


@dataclass(frozen=True)
class BeatSettings:
    """Analysis settings: librosa's hop (at 22050 Hz) and whether beats are aligned to attacks."""

    hop: int = 256
    refine: bool = True


@dataclass(frozen=True)
class BeatGrid:
    """A song's timing as a chart needs it.

    ``bpms`` are ``(beat, bpm)`` and ``stops`` ``(beat, seconds)``; beat 0 is at ``-offset``
    seconds. ``beats``/``beat_numbers`` are the grid beats inside the music (first to last
    measured attack), ``strength`` their attack strength (0 where none was found).
    """

    offset: float
    bpms: tuple[tuple[float, float], ...]
    stops: tuple[tuple[float, float], ...]
    beats: np.ndarray
    beat_numbers: np.ndarray
    strength: np.ndarray
    rms_error: float  # residual of the measured beats around the grid (seconds)

    def time_of(self, beat: np.ndarray | float) -> np.ndarray:
        """Song time of (fractional) chart beats, stops included (a beat on a stop: the stop's start)."""
        b = np.asarray(beat, dtype=np.float64)
        starts = np.array([s for s, _ in self.bpms])
        periods = 60.0 / np.array([v for _, v in self.bpms])
        t = -self.offset + periods[0] * b
        for j in range(1, len(starts)):
            t = t + (periods[j] - periods[j - 1]) * np.maximum(0.0, b - starts[j])
        for s, sec in self.stops:
            t = t + np.where(b > s, sec, 0.0)
        return t


def analyze_beats(audio: Audio, settings: BeatSettings = BeatSettings()) -> BeatGrid:
    """The beat grid of ``audio``; :class:`AudioError` when no steady beat can be found."""
    import librosa
    from scipy import stats

    x, sr = audio.samples, audio.sr
    env, fps = onset_envelope(x, sr, settings.hop)
    prior = stats.uniform(BPM_RANGE[0], BPM_RANGE[1] - BPM_RANGE[0])
    # one tempogram (librosa's default 8 s window) for both tempo estimates below
    window = int(librosa.time_to_frames(8.0, sr=ANALYSIS_SR, hop_length=settings.hop))
    tg = librosa.feature.tempogram(onset_envelope=env, sr=ANALYSIS_SR, hop_length=settings.hop, win_length=window)
    local_bpm = _steady(librosa.feature.tempo(tg=tg, sr=ANALYSIS_SR, hop_length=settings.hop,
                                              aggregate=None, prior=prior), fps)
    _, frames = librosa.beat.beat_track(onset_envelope=env, sr=ANALYSIS_SR, hop_length=settings.hop,
                                        bpm=local_bpm, units="frames")
    if frames.shape[0] < MIN_BEATS:
        raise AudioError(f"{_name(audio)}: no steady beat found ({frames.shape[0]} beats)")
    t = frames / fps
    if settings.refine:
        period = float(np.median(np.diff(t)))
        found = attack_times(x, sr, t, before=min(0.07, 0.3 * period), after=min(0.03, 0.15 * period))
        t = np.where(found.strength > 0, found.times, t)
    k, keep = number_beats(t)
    k, t = k[keep], t[keep]
    fit = fit_tempo(k, t)
    # The octave: librosa's tempo with its default prior (around 120 BPM) picks between, say, 90 and 180;
    # the chart range has the last word.
    typical = float(librosa.feature.tempo(tg=tg, sr=ANALYSIS_SR, hop_length=settings.hop)[0])
    k, t, fit = _octave(k, t, fit, typical, env, fps)
    strength = _envelope_at(env, fps, t)
    if settings.refine:
        count = -1
        for _ in range(GROW_ROUNDS):  # each round the grid reaches a little further into the music
            k, t, strength = _measure_grid(x, sr, fit, int(k.min()), int(k.max()))
            fit = fit_tempo(k, t)
            if k.shape[0] == count:
                break
            count = k.shape[0]
        k, t, strength, fit = settle_knots(x, sr, fit, k, t, strength)
    grid = _grid(audio, fit, k, strength)
    # Unrefined beats sit on whole envelope frames: their scatter is the frame's, not the music's.
    _check_steady(audio, grid, MAX_SCATTER_S if settings.refine else max(MAX_SCATTER_S, settings.hop / ANALYSIS_SR))
    return grid


def _check_steady(audio: Audio, grid: BeatGrid, max_scatter: float) -> None:
    """Refuse a grid that does not describe the music: scattered beats, or beats over a small part of it."""
    if grid.rms_error > max_scatter:
        raise AudioError(f"{_name(audio)}: no steady beat found (beats scatter by {grid.rms_error * 1000:.0f} ms)")
    covered = float(grid.beats[-1] - grid.beats[0]) if grid.beats.shape[0] > 1 else 0.0
    if covered < MIN_COVERAGE * audio.duration:
        raise AudioError(f"{_name(audio)}: no steady beat found (a beat only over {covered:.0f} s of "
                         f"{audio.duration:.0f} s)")


def _steady(local_bpm: np.ndarray, fps: float) -> np.ndarray:
    """librosa's local tempo without its jumps to related tempi (2/3, 3/4, 2x...): each frame is folded
    to the related tempo nearest a long running median (``REFERENCE_S``), then median-filtered."""
    from scipy import ndimage

    log_bpm = np.log(local_bpm)
    reference = ndimage.median_filter(log_bpm, size=max(1, int(REFERENCE_S * fps)) | 1, mode="nearest")
    ratios = np.log(np.array(FOLD_RATIOS))
    candidates = log_bpm[:, None] + ratios[None, :]
    folded = candidates[np.arange(log_bpm.shape[0]), np.argmin(np.abs(candidates - reference[:, None]), axis=1)]
    return np.exp(ndimage.median_filter(folded, size=max(1, int(STEADY_S * fps)) | 1, mode="nearest"))


def _octave_factor(bpm: float, typical: float) -> float:
    """The power of two that brings ``bpm`` into ``BPM_RANGE``, nearest to the ``typical`` tempo."""
    factors = [f for f in (0.25, 0.5, 1.0, 2.0, 4.0) if BPM_RANGE[0] <= bpm * f <= BPM_RANGE[1]]
    if not factors:
        return 1.0
    return min(factors, key=lambda f: (abs(np.log(bpm * f / max(typical, 1.0))), abs(np.log(f))))


def _octave(k: np.ndarray, t: np.ndarray, fit: TempoFit, typical: float, env: np.ndarray, fps: float
            ) -> tuple[np.ndarray, np.ndarray, TempoFit]:
    """Renumber the beats by the octave factor: doubling adds the missing half beats (measured later),
    halving keeps the stronger of the two beat parities."""
    factor = _octave_factor(60.0 / float(np.median(np.diff(t) / np.diff(k))), typical)
    if factor == 1.0:
        return k, t, fit
    if factor > 1.0:
        k = k * int(factor)
    else:
        step = int(round(1 / factor))
        power = _envelope_at(env, fps, t)
        parity = int(np.argmax([np.sum(power[k % step == p]) for p in range(step)]))
        keep = k % step == parity
        k, t = (k[keep] - parity) // step, t[keep]
    return k, t, fit_tempo(k, t)


def _envelope_at(env: np.ndarray, fps: float, t: np.ndarray) -> np.ndarray:
    """The onset envelope's peak in the 50 ms after each time (its lag), as a beat strength."""
    frames = np.round(np.asarray(t) * fps).astype(np.int64)
    span = max(1, int(round(0.05 * fps)))
    idx = np.clip(frames[:, None] + np.arange(span + 1)[None, :], 0, env.shape[0] - 1)
    return env[idx].max(axis=1)


def _measure_grid(x: np.ndarray, sr: int, fit: TempoFit, k0: int, k1: int
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Measure the attack of every grid beat from ``k0`` to ``k1``; keep the clear ones."""
    reach = int(x.shape[0] / sr / (60.0 / max(fit.bpms))) + 1  # the grid may extend to the whole file
    ks = np.arange(k0 - reach, k1 + reach + 1)
    g = grid_times(ks, fit.t0, fit.starts, 60.0 / np.array(fit.bpms))
    inside = (g >= 0) & (g <= x.shape[0] / sr)
    ks, g = ks[inside], g[inside]
    period = 60.0 / max(fit.bpms)
    window = min(0.025, 0.12 * period)
    found = attack_times(x, sr, g, before=window, after=window)
    positive = found.strength[found.strength > 0]
    floor = 0.2 * float(np.median(positive)) if positive.size else np.inf
    ok = (found.strength > floor) & (np.abs(found.times - g) < 0.9 * window)
    if np.sum(ok) < MIN_BEATS:
        return ks, g, found.strength
    return ks[ok], found.times[ok], found.strength[ok]


def _grid(audio: Audio, fit: TempoFit, k: np.ndarray, strength: np.ndarray) -> BeatGrid:
    """Chart timing from the fit: silent whole beats become stops, beat 0 a downbeat."""
    x, sr = audio.samples, audio.sr
    periods = 60.0 / np.array(fit.bpms)
    ks = np.arange(int(k.min()), int(k.max()) + 1)
    g = grid_times(ks, fit.t0, fit.starts, periods)
    power = dict(zip(k.tolist(), strength.tolist(), strict=True))
    beat_strength = np.array([power.get(q, 0.0) for q in ks.tolist()])
    silent = _silent_beats(x, sr, g, 60.0 / np.array([fit.bpms[_segment(fit, q)] for q in ks.tolist()]))
    stop_beats = _stop_runs(silent)
    phase = _downbeat_phase(x, sr, ks, g, beat_strength, silent)
    first = int(ks[0])
    k_zero = first - ((first - phase) % 4)
    # Chart beat of every internal beat number: stop beats are removed from the count.
    removed = np.zeros(ks.shape[0], dtype=np.int64)
    stops = []
    for lo, hi in stop_beats:
        removed[hi + 1:] += hi - lo + 1
        before = int(ks[lo - 1])  # the stop sits on the last sounding beat before the silence
        length = float(g[hi + 1] - g[lo - 1]) - periods[_segment(fit, before)]
        stops.append((float(before - k_zero - int(removed[lo - 1])), round(length, 3)))
    chart_of = {int(q): int(q) - k_zero - int(r) for q, r in zip(ks, removed, strict=True)}
    keep = np.ones(ks.shape[0], dtype=bool)
    for lo, hi in stop_beats:
        keep[lo: hi + 1] = False
    bpms = []
    for j, start in enumerate(fit.starts):
        beat = 0 if j == 0 else chart_of.get(start, start - k_zero)
        bpms.append((float(beat), float(fit.bpms[j])))
    t_zero = float(grid_times(np.array([k_zero]), fit.t0, fit.starts, periods)[0])
    return BeatGrid(-t_zero, tuple(bpms), tuple(stops), g[keep],
                    np.array([chart_of[int(q)] for q in ks[keep]]), beat_strength[keep], fit.rms)


def _segment(fit: TempoFit, q: int) -> int:
    return max(0, int(np.searchsorted(np.array(fit.starts[1:]), q, side="right")))


def _silent_beats(x: np.ndarray, sr: int, g: np.ndarray, periods: np.ndarray) -> np.ndarray:
    """Whether the audio around each grid beat (±0.4 beat) is silent, relative to the song's RMS."""
    ref = float(np.sqrt(np.mean(x.astype(np.float64) ** 2))) + 1e-12
    out = np.zeros(g.shape[0], dtype=bool)
    for i, (c, p) in enumerate(zip(g.tolist(), periods.tolist(), strict=True)):
        a, b = max(0, int((c - 0.4 * p) * sr)), min(x.shape[0], int((c + 0.4 * p) * sr))
        if b > a:
            rms = float(np.sqrt(np.mean(x[a:b].astype(np.float64) ** 2)))
            out[i] = rms < ref * 10 ** (SILENT_DB / 20)
    return out


def _stop_runs(silent: np.ndarray) -> list[tuple[int, int]]:
    """Runs ``(first, last)`` of silent beats with music on both sides, up to ``MAX_STOP_BEATS`` long."""
    runs, i, n = [], 1, silent.shape[0]
    while i < n - 1:
        if silent[i] and not silent[i - 1]:
            j = i
            while j + 1 < n and silent[j + 1]:
                j += 1
            if j + 1 < n and j - i + 1 <= MAX_STOP_BEATS:
                runs.append((i, j))
            i = j + 1
        else:
            i += 1
    return runs


def _downbeat_phase(x: np.ndarray, sr: int, ks: np.ndarray, g: np.ndarray, strength: np.ndarray,
                    silent: np.ndarray) -> int:
    """The beat number mod 4 that carries the most bass energy just after its attack (kicks on 1),
    the first music beat's phase favoured."""
    from scipy import signal

    sos = signal.butter(2, 150.0, btype="low", fs=sr, output="sos")
    score = np.zeros(4)
    for q, c, s, quiet in zip(ks.tolist(), g.tolist(), strength.tolist(), silent.tolist(), strict=True):
        a, b = max(0, int(c * sr)), min(x.shape[0], int((c + 0.06) * sr))
        if quiet or b - a < 16 or s <= 0:
            continue
        low = signal.sosfilt(sos, x[a:b])
        score[q % 4] += float(np.sqrt(np.mean(low * low))) + 0.5 * s
    score[int(ks[0]) % 4] *= FIRST_BEAT_BIAS  # music mostly starts on a downbeat
    return int(np.argmax(score))


def _name(audio: Audio) -> str:
    return str(audio.path) if audio.path is not None else "<audio>"
