"""Beat tracking for charts: the tempo a chart author would write, on the beat, accurate to the millisecond.

1. librosa's onset envelope and its autocorrelation tempogram. The tempo level (the strongest
   periodicity under a tempo preference) is chosen against its relatives 1/2, 2/3, 3/2 and 2 with a
   margin (:mod:`pulse`).
2. A song whose local tempo stays at that level (up to octave slips of the local estimate) gets a
   one-tempo grid grown from the middle of the music, put on the beat rather than the off-beat
   (:mod:`steady`).
3. Other songs go through librosa's dynamic-programming tracker with a time-varying tempo whose prior is
   the chart range (``BPM_RANGE``); its candidates move to the start of the attack before them
   (:mod:`onsets`), are numbered (missed ones counted) and put on the chosen tempo level.
4. Every grid beat is measured again in a narrow window and the grid refitted in segments (:mod:`tempo`:
   a tempo change only with the evidence for it, BPMs as round as the fit allows); a change the beats
   cannot place is placed by the notes around it (:mod:`knots`); whole silent beats become stops.
5. Beat 0 is put on a downbeat (the bar phase with the most low-frequency attack).

Every grid comes with a :class:`BeatReport`: the choices' margins and a confidence in 0..1. A grid is
refused only when the audio has no beat at all (``MIN_CLARITY``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from game.audio.decode import Audio, AudioError
from game.audio.knots import settle_knots
from game.audio.onsets import ANALYSIS_SR, attack_times, onset_envelope
from game.audio.pulse import (
    POWERS_OF_TWO,
    PRIOR_BPM,
    PRIOR_OCTAVES,
    RATIOS,
    LevelChoice,
    PhaseChoice,
    beat_phase,
    choose_level,
    tempogram,
)
from game.audio.steady import envelope_at, music_span, steady_grid
from game.audio.tempo import TempoFit, fit_tempo, grid_times, number_beats

__all__ = ["BPM_RANGE", "BeatGrid", "BeatReport", "BeatSettings", "analyze_beats"]

BPM_RANGE = (90.0, 220.0)  # where dance charts sit: the tracker's local tempo prior
MIN_BEATS = 8
TEMPOGRAM_STEP = 16  # the tempogram is taken every this many envelope frames (~0.19 s at hop 256)
GROW_ROUNDS = 8  # grid measurements at most (they stop once no beat is added)
MIN_COVERAGE = 0.25  # the grid must span at least this share of the file
REFERENCE_S = 12.0  # the tracker's local tempo is folded to the related tempo nearest a median this long
STEADY_S = 4.0  # ... then median-filtered over this long
FOLD_RATIOS = (0.5, 2 / 3, 1.0, 1.5, 2.0)
STEADY_OCTAVES = 0.3  # the one-tempo check: local tempo peaks under a prior this narrow around the level...
STEADY_TOL = 0.04  # ... within this fraction of it, or of an octave of it...
STEADY_SHARE = 0.7  # ... on at least this share of the song; and its parts choose the same level (or octaves)
STEADY_PART_S = 10.0  # parts of about this long (4 to 12 of them)
STEADY_PARTS_SHARE = 2 / 3  # ... on at least this share of the parts
SILENT_DB = -45.0  # a beat window this far below the song's RMS is silent (a stop or a break)
FIRST_BEAT_BIAS = 1.3  # the downbeat evidence must beat the first music beat's phase by this factor
MAX_STOP_BEATS = 4  # longer silences inside the music are left as silent beats
MARGIN_SCALE = 0.1  # a choice's margin counts 1 - exp(-margin / this) towards the confidence
SCATTER_S = 0.02  # beats scattering this much (RMS) around the grid count exp(-1) towards the confidence
CONTRAST_S = 0.05  # the envelope's peak this long after a moment is its onset strength
CLEAR_CONTRAST = 2.0  # beats this many times as strong as any moment of the music are clearly beats
MIN_CLARITY = 0.5  # below this (beats 1.5 times any moment) there is no beat to chart


@dataclass(frozen=True)
class BeatSettings:
    """Analysis settings: librosa's hop (at 22050 Hz) and whether beats are aligned to attacks."""

    hop: int = 256
    refine: bool = True


@dataclass(frozen=True)
class BeatReport:
    """How the grid was found and how sure it is.

    ``method``: "steady" (one tempo grown over the song) or "tracked" (librosa's tracker); ``level``: the
    tempo octave chosen (``scores`` per ratio of the tracked tempo, ``margin`` over the runner-up);
    ``phase``: on the beat or shifted by half a beat, with its margin; ``clarity``: how much the beats stand
    out of the music's onsets (0..1, ``CLEAR_CONTRAST``); ``hit_rate``: share of the grid's beats inside
    the music with a clear attack; ``confidence``: clarity times hit rate times the scatter's and the two
    margins' shares (``SCATTER_S``, ``MARGIN_SCALE``).
    """

    method: str
    level: LevelChoice
    phase: PhaseChoice
    clarity: float
    hit_rate: float
    confidence: float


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
    report: BeatReport | None = None

    @property
    def confidence(self) -> float:
        """How sure the analysis is of this grid (0..1; 1 without a report)."""
        return self.report.confidence if self.report is not None else 1.0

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
    """The beat grid of ``audio``; :class:`AudioError` only when the audio has no beat at all."""
    import librosa

    x, sr = audio.samples, audio.sr
    env, fps = onset_envelope(x, sr, settings.hop)
    window = int(librosa.time_to_frames(8.0, sr=ANALYSIS_SR, hop_length=settings.hop))
    tg = tempogram(env, window, TEMPOGRAM_STEP)  # column j: envelope frame j * TEMPOGRAM_STEP
    bpms = librosa.tempo_frequencies(tg.shape[0], sr=ANALYSIS_SR, hop_length=settings.hop)
    typical = float(librosa.feature.tempo(tg=tg, sr=ANALYSIS_SR, hop_length=settings.hop, start_bpm=PRIOR_BPM,
                                          std_bpm=PRIOR_OCTAVES)[0])
    level = choose_level([(tg.mean(axis=1), typical, 1.0)], bpms, RATIOS)
    bpm = typical * level.factor
    found = None
    if settings.refine and _one_tempo(tg, bpms, bpm, fps):
        found = steady_grid(x, sr, env, fps, bpm)
    if found is not None:
        k, t, strength = found.beats
        fit = fit_tempo(k, t)
        method, phase = "steady", found.phase
        if len(fit.starts) > 1:
            k, t, strength, fit = settle_knots(x, sr, fit, k, t, strength)
    else:
        method = "tracked"
        k, t, strength, fit, level, phase = _tracked(audio, settings, env, fps, tg, bpms)
    grid = _grid(audio, fit, k, strength)
    span = music_span(x, sr)
    clarity = _clarity(env, fps, grid, span)
    hit_rate = _hit_rate(grid, span)
    confidence = (clarity * hit_rate * float(np.exp(-fit.rms / SCATTER_S)) * _share(level.margin)
                  * _share(phase.margin))
    grid = BeatGrid(grid.offset, grid.bpms, grid.stops, grid.beats, grid.beat_numbers, grid.strength,
                    grid.rms_error, BeatReport(method, level, phase, clarity, hit_rate, confidence))
    _check_beat(audio, grid)
    return grid


def _clarity(env: np.ndarray, fps: float, grid: BeatGrid, span: tuple[float, float]) -> float:
    """How much the pulse stands out: the onset envelope just after the grid's beats (or its half-beats, when
    those are the louder) over its level just after any moment of the music, mapped from 1 (no pulse) to
    ``CLEAR_CONTRAST`` (clear) onto 0..1."""
    a, b = int(span[0] * fps), max(int(span[0] * fps) + 1, int(span[1] * fps))
    last = float(grid.beat_numbers.max()) + 5.0 if grid.beat_numbers.size else 4.0
    frames = np.arange(a, min(b, env.shape[0])) / fps
    base = float(np.mean(envelope_at(env, fps, frames, CONTRAST_S))) + 1e-12 if frames.size else 1.0
    contrast = 0.0
    for shift in (0.0, 0.5):
        beats = grid.time_of(np.arange(-4.0, last) + shift)
        beats = beats[(beats >= span[0]) & (beats <= span[1])]
        if beats.size:
            contrast = max(contrast, float(np.mean(envelope_at(env, fps, beats, CONTRAST_S))) / base)
    return float(np.clip((contrast - 1.0) / (CLEAR_CONTRAST - 1.0), 0.0, 1.0))


def _share(margin: float) -> float:
    return float(1.0 - np.exp(-max(margin, 0.0) / MARGIN_SCALE))


def _one_tempo(tg: np.ndarray, bpms: np.ndarray, bpm: float, fps: float) -> bool:
    """Whether the song keeps one tempo: its local tempo (near ``bpm``) stays at ``bpm`` or an octave of it,
    and its parts (about ``STEADY_PART_S`` long) choose levels an octave apart at most."""
    with np.errstate(divide="ignore"):
        prior = -0.5 * (np.log2(bpms / bpm) / STEADY_OCTAVES) ** 2
    prior[~np.isfinite(prior)] = -np.inf
    local = bpms[np.argmax(np.log(np.maximum(tg, 1e-6)) + prior[:, None], axis=0)]
    octaves = np.log2(local / bpm)
    if np.mean(np.abs(octaves - np.round(octaves)) < np.log2(1 + STEADY_TOL)) < STEADY_SHARE:
        return False
    n = int(min(12, max(4, tg.shape[1] * TEMPOGRAM_STEP / fps / STEADY_PART_S)))
    chosen = [bpm * choose_level([(tg[:, part].mean(axis=1), bpm, 1.0)], bpms, RATIOS).factor
              for part in np.array_split(np.arange(tg.shape[1]), n)]
    classes = np.round(np.log2(np.array(chosen) / bpm) * 12) % 12  # semitone class: octaves are one class
    return float(np.max(np.bincount(classes.astype(np.int64)))) / n >= STEADY_PARTS_SHARE


def _tracked(audio: Audio, settings: BeatSettings, env: np.ndarray, fps: float, tg: np.ndarray, bpms: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, TempoFit, LevelChoice, PhaseChoice]:
    """The tracker's path: candidate beats, numbered, on the chosen level, measured and fitted in segments."""
    import librosa
    from scipy import stats

    x, sr = audio.samples, audio.sr
    prior = stats.uniform(BPM_RANGE[0], BPM_RANGE[1] - BPM_RANGE[0])
    local = librosa.feature.tempo(tg=tg, sr=ANALYSIS_SR, hop_length=settings.hop, aggregate=None, prior=prior)
    local_bpm = _steady(np.repeat(local, TEMPOGRAM_STEP)[: env.shape[0]], fps)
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
    if k.shape[0] < MIN_BEATS:
        raise AudioError(f"{_name(audio)}: no steady beat found ({k.shape[0]} regular beats)")
    fit = fit_tempo(k, t)
    level = _segment_level(fit, k, t, tg, bpms, fps)
    k, t, fit = _octave(k, t, fit, level.factor, env, fps)
    strength = envelope_at(env, fps, t)
    if settings.refine:
        k, t, strength, fit = _grow_grid(x, sr, fit, k)
    phase = _tracked_phase(x, sr, env, fps, fit, k)
    if settings.refine:
        if phase.shift:
            k, t, strength, fit = _grow_grid(x, sr, fit, k, shift=0.5)
        k, t, strength, fit = settle_knots(x, sr, fit, k, t, strength)
    return k, t, strength, fit, level, phase


def _grow_grid(x: np.ndarray, sr: int, fit: TempoFit, k: np.ndarray, shift: float = 0.0
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, TempoFit]:
    """Measure the grid (each round reaching a little further into the music) until no beat is added."""
    count = -1
    k0, k1 = int(k.min()), int(k.max())
    for _ in range(GROW_ROUNDS):
        k, t, strength = _measure_grid(x, sr, fit, k0, k1, shift)
        shift = 0.0
        fit = fit_tempo(k, t)
        if k.shape[0] == count:
            break
        count = k.shape[0]
        k0, k1 = int(k.min()), int(k.max())
    return k, t, strength, fit


def _tracked_phase(x: np.ndarray, sr: int, env: np.ndarray, fps: float, fit: TempoFit, k: np.ndarray
                   ) -> PhaseChoice:
    """On the beat or half a beat later, by the envelope's strength at the grid's beats over the music."""
    span = music_span(x, sr)
    ks = np.arange(int(k.min()), int(k.max()) + 1)
    periods = 60.0 / np.array(fit.bpms)
    g = grid_times(ks, fit.t0, fit.starts, periods)
    inside = (g >= span[0]) & (g <= span[1])
    half = grid_times(ks + 0.5, fit.t0, fit.starts, periods)
    return beat_phase(envelope_at(env, fps, g[inside]), envelope_at(env, fps, half[inside]))


def _segment_level(fit: TempoFit, k: np.ndarray, t: np.ndarray, tg: np.ndarray, bpms: np.ndarray, fps: float
                   ) -> LevelChoice:
    """The octave of the tracked tempo: each tempo segment's tempogram over its own stretch of the song."""
    bounds = list(fit.starts[1:])
    parts = []
    for j, bpm in enumerate(fit.bpms):
        sel = (k >= (fit.starts[j] if j else k.min())) & (k < (bounds[j] if j < len(bounds) else k.max() + 1))
        if np.sum(sel) < 2:
            continue
        a, b = (int(v * fps / TEMPOGRAM_STEP) for v in (t[sel].min(), t[sel].max()))
        frames = slice(max(0, a), max(a + 1, min(tg.shape[1], b)))
        parts.append((tg[:, frames].mean(axis=1), float(bpm), float(t[sel].max() - t[sel].min())))
    return choose_level(parts or [(tg.mean(axis=1), float(np.median(fit.bpms)), 1.0)], bpms, POWERS_OF_TWO)


def _hit_rate(grid: BeatGrid, span: tuple[float, float]) -> float:
    """Share of the grid's beats inside the music that have a clear attack (those the fit measured)."""
    inside = (grid.beats >= span[0]) & (grid.beats <= span[1])
    if not np.any(inside):
        return 0.0
    return float(min(1.0, np.sum(grid.strength[inside] > 0) / np.sum(inside)))


def _check_beat(audio: Audio, grid: BeatGrid) -> None:
    """Refuse audio with no beat to chart: beats that do not stand out, or beats over a small part of the file."""
    clarity = grid.report.clarity if grid.report is not None else 1.0
    if clarity < MIN_CLARITY:
        stands, needs = (1.0 + c * (CLEAR_CONTRAST - 1.0) for c in (clarity, MIN_CLARITY))
        raise AudioError(f"{_name(audio)}: no steady beat found (its strongest pulse stands out {stands:.2f}x from "
                         f"the rest of the audio; a beat needs {needs:.1f}x)")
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


def _octave(k: np.ndarray, t: np.ndarray, fit: TempoFit, factor: float, env: np.ndarray, fps: float
            ) -> tuple[np.ndarray, np.ndarray, TempoFit]:
    """Renumber the beats by the octave factor: doubling adds the missing half beats (measured later),
    halving keeps the stronger of the two beat parities."""
    if factor == 1.0:
        return k, t, fit
    if factor > 1.0:
        k = k * int(factor)
    else:
        step = int(round(1 / factor))
        power = envelope_at(env, fps, t)
        parity = int(np.argmax([np.sum(power[k % step == p]) for p in range(step)]))
        keep = k % step == parity
        k, t = (k[keep] - parity) // step, t[keep]
    return k, t, fit_tempo(k, t)


def _measure_grid(x: np.ndarray, sr: int, fit: TempoFit, k0: int, k1: int, shift: float = 0.0
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Measure the attack of every grid beat from ``k0`` to ``k1`` (``shift`` beats later); keep the clear ones."""
    reach = int(x.shape[0] / sr / (60.0 / max(fit.bpms))) + 1  # the grid may extend to the whole file
    ks = np.arange(k0 - reach, k1 + reach + 1)
    g = grid_times(ks + shift, fit.t0, fit.starts, 60.0 / np.array(fit.bpms))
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
