"""GL-free song and chart records, as the loader returns them."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from game.chart.notes import NoteTrack


@dataclass(frozen=True)
class Chart:
    """One playable dance-single chart, with its notes already in seconds.

    ``timing`` is the chart's :class:`game.chart.timing.TimingMap` (per-chart
    timing in .ssc files), used for display (beat <-> seconds) only.
    ``unsupported`` lists note types that were dropped, e.g. ``["lift x3"]``.
    """

    difficulty: str  # Beginner, Easy, Medium, Hard, Challenge, Edit
    meter: int
    description: str
    notes: NoteTrack
    timing: object  # TimingMap; typed loosely to keep this module import-light
    unsupported: tuple[str, ...] = ()


@dataclass(frozen=True)
class Song:
    """A song folder: metadata, the audio file and its dance-single charts."""

    title: str
    artist: str
    folder: Path
    simfile_path: Path
    music_path: Path | None  # None when the audio file is missing
    bpm_range: tuple[float, float]  # display BPM (min, max)
    length_s: float  # last note's end (or the audio length when known)
    sample_start: float
    sample_length: float
    stage: str | None  # the song's default stage (#CAM2DANCESTAGE or None)
    charts: tuple[Chart, ...] = field(default=())
    warnings: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        """The song's folder name, used to match ``--song``."""
        return self.folder.name


@dataclass(frozen=True)
class BrokenSong:
    """A song folder that could not be loaded, and why (one clear line)."""

    folder: Path
    reason: str
