"""Write a generated StepMania song folder: the audio copied, an .ssc with the timing and the charts.

The title and artist come from the audio file's tags, the title from its file name when it has none. The
.ssc opens with comment lines saying how sure the beat analysis is (:func:`confidence_lines`): a chart is
written for every song with a beat, however unsure.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path

import numpy as np
from simfile.ssc import SSCSimfile
from simfile.timing import Beat, BeatValue, BeatValues

from game.atomic import write_bytes_atomic, write_text_atomic
from game.audio.beats import BeatGrid, BeatSettings, analyze_beats
from game.audio.decode import AudioError, AudioTags, load_audio, read_tags
from game.chart.autochart import AutoChart, generate_charts
from game.chart.ssc_writer import PREVIEW_S, add_charts

__all__ = ["CREDIT", "AutochartResult", "autochart_file", "chart_file", "confidence_lines", "make_simfile",
           "song_folder_name"]

CREDIT = "Cam2Dance autochart"
Progress = Callable[[float, str], None]  # (fraction done, what is happening)


def song_folder_name(audio_path: Path) -> str:
    """A folder name from the file's stem: letters, digits, spaces, ``-_.()`` only."""
    name = re.sub(r"[^\w\-. ()]+", "_", Path(audio_path).stem).strip(" .") or "song"
    return name[:80]


def _beat(b: float) -> Beat:
    return Beat(round(b * 48), 48)


def make_simfile(title: str, music: str, grid: BeatGrid, charts: list[AutoChart], length_s: float,
                 artist: str = "") -> SSCSimfile:
    """The .ssc: song-wide timing from the beat grid, one dance-single chart per difficulty."""
    sm = SSCSimfile.blank()
    sm.title = title
    sm.artist = artist
    sm.credit = CREDIT
    sm.music = music
    sm.offset = f"{grid.offset:.3f}"
    sm.bpms = str(BeatValues(BeatValue(_beat(b), Decimal(f"{v:.3f}")) for b, v in grid.bpms))
    sm.stops = str(BeatValues(BeatValue(_beat(b), Decimal(f"{v:.3f}")) for b, v in grid.stops))
    low, high = min(v for _, v in grid.bpms), max(v for _, v in grid.bpms)
    sm.displaybpm = f"{low:.0f}" if round(low) == round(high) else f"{low:.0f}:{high:.0f}"
    sm.samplestart = f"{max(0.0, min(length_s * 0.35, length_s - PREVIEW_S)):.3f}"
    sm.samplelength = f"{PREVIEW_S:.3f}"
    sm.musiclength = f"{length_s:.3f}"
    add_charts(sm, charts, CREDIT, "autochart")
    return sm


def confidence_lines(grid: BeatGrid) -> list[str]:
    """What the analysis chose and how sure it is, one line each (the command prints them, the .ssc keeps them
    as comments)."""
    r = grid.report
    if r is None:
        return []
    bpms = ", ".join(f"{v:g}" for _, v in grid.bpms)
    return [f"beat confidence {r.confidence:.2f} ({'one tempo' if r.method == 'steady' else 'tracked'}; "
            f"BPM {bpms}; {len(grid.bpms) - 1} tempo changes, {len(grid.stops)} stops)",
            f"tempo level x{r.level.factor:.3g} of the strongest pulse, margin {r.level.margin:.2f}; "
            f"{'half-beat shifted' if r.phase.shift else 'on the beat'}, margin {r.phase.margin:.2f}; "
            f"beats clear {r.clarity:.2f}, found on {r.hit_rate:.0%} of the grid, scatter "
            f"{grid.rms_error * 1000:.1f} ms"]


@dataclass(frozen=True)
class AutochartResult:
    """What charting one file made: the .ssc, its timing and charts, the names it got and the time it took."""

    ssc: Path
    grid: BeatGrid
    charts: tuple[AutoChart, ...]
    tags: AudioTags
    title: str
    seconds: float
    audio_seconds: float


def chart_file(audio_path: Path, out_dir: Path, difficulties: tuple[str, ...] | None = None,
               settings: BeatSettings | None = None, progress: Progress | None = None) -> AutochartResult:
    """Analyse ``audio_path`` and write ``out_dir/<name>/<name>.ssc`` plus the audio.

    Raises :class:`game.audio.decode.AudioError` (one line naming the file) for unusable audio.
    """
    def report(done: float, what: str) -> None:
        if progress is not None:
            progress(done, what)

    start = time.perf_counter()
    audio_path = Path(audio_path)
    report(0.0, "decoding")
    audio = load_audio(audio_path)
    tags = read_tags(audio_path)
    report(0.2, "tracking beats")
    try:
        grid = analyze_beats(audio, settings or BeatSettings())
    except (ValueError, IndexError, ArithmeticError, np.linalg.LinAlgError) as exc:  # no usable beat grid
        raise AudioError(f"{audio_path}: no steady beat found ({type(exc).__name__})") from None
    report(0.7, "placing steps")
    charts = generate_charts(audio, grid, difficulties, seed=sum(audio_path.name.encode()))
    report(0.9, "writing")
    name = song_folder_name(audio_path)
    folder = Path(out_dir) / name
    folder.mkdir(parents=True, exist_ok=True)
    music = f"{name}{audio_path.suffix.lower()}"
    target = folder / music
    if not target.exists() or target.resolve() != audio_path.resolve():
        write_bytes_atomic(target, audio_path.read_bytes())
    ssc = folder / f"{name}.ssc"
    title = tags.title or audio_path.stem
    text = str(make_simfile(title, music, grid, charts, audio.duration, tags.artist))
    comments = "".join(f"// {CREDIT}: {line}\n" for line in confidence_lines(grid))
    write_text_atomic(ssc, comments + text)
    report(1.0, "done")
    return AutochartResult(ssc, grid, tuple(charts), tags, title, time.perf_counter() - start, audio.duration)


def autochart_file(audio_path: Path, out_dir: Path, difficulties: tuple[str, ...] | None = None,
                   settings: BeatSettings | None = None, progress: Progress | None = None) -> Path:
    """:func:`chart_file`'s .ssc path."""
    return chart_file(audio_path, out_dir, difficulties, settings, progress).ssc


def failure_message(path: Path, exc: BaseException) -> str:
    """The one line the ``autochart`` command (and song select) shows for ``exc`` while charting ``path``."""
    if isinstance(exc, AudioError):
        return f"autochart: {exc}"
    if isinstance(exc, OSError):
        return f"autochart: {path}: {exc.strerror or exc}"
    return f"autochart: {path}: unexpected error: {type(exc).__name__}: {exc}"
