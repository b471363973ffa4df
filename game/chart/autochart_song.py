"""Write a generated StepMania song folder: the audio copied, an .ssc with the timing and the charts."""

from __future__ import annotations

import re
from collections.abc import Callable
from decimal import Decimal
from pathlib import Path

import numpy as np
from simfile.ssc import SSCSimfile
from simfile.timing import Beat, BeatValue, BeatValues

from game.atomic import write_bytes_atomic, write_text_atomic
from game.audio.beats import BeatGrid, BeatSettings, analyze_beats
from game.audio.decode import AudioError, load_audio
from game.chart.autochart import AutoChart, generate_charts
from game.chart.ssc_writer import PREVIEW_S, add_charts

__all__ = ["CREDIT", "autochart_file", "make_simfile", "song_folder_name"]

CREDIT = "Cam2Dance autochart"
Progress = Callable[[float, str], None]  # (fraction done, what is happening)


def song_folder_name(audio_path: Path) -> str:
    """A folder name from the file's stem: letters, digits, spaces, ``-_.()`` only."""
    name = re.sub(r"[^\w\-. ()]+", "_", Path(audio_path).stem).strip(" .") or "song"
    return name[:80]


def _beat(b: float) -> Beat:
    return Beat(round(b * 48), 48)


def make_simfile(title: str, music: str, grid: BeatGrid, charts: list[AutoChart], length_s: float) -> SSCSimfile:
    """The .ssc: song-wide timing from the beat grid, one dance-single chart per difficulty."""
    sm = SSCSimfile.blank()
    sm.title = title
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


def autochart_file(audio_path: Path, out_dir: Path, difficulties: tuple[str, ...] | None = None,
                   settings: BeatSettings | None = None, progress: Progress | None = None) -> Path:
    """Analyse ``audio_path`` and write ``out_dir/<name>/<name>.ssc`` plus the audio; returns the .ssc path.

    Raises :class:`game.audio.decode.AudioError` (one line naming the file) for unusable audio.
    """
    def report(done: float, what: str) -> None:
        if progress is not None:
            progress(done, what)

    audio_path = Path(audio_path)
    report(0.0, "decoding")
    audio = load_audio(audio_path)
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
    write_text_atomic(ssc, str(make_simfile(audio_path.stem, music, grid, charts, audio.duration)))
    report(1.0, "done")
    return ssc


def failure_message(path: Path, exc: BaseException) -> str:
    """The one line the ``autochart`` command (and song select) shows for ``exc`` while charting ``path``."""
    if isinstance(exc, AudioError):
        return f"autochart: {exc}"
    if isinstance(exc, OSError):
        return f"autochart: {path}: {exc.strerror or exc}"
    return f"autochart: {path}: unexpected error: {type(exc).__name__}: {exc}"
