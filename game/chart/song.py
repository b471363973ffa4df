"""GL-free song and chart records, as the loader returns them."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from game.chart.notes import NoteTrack
from game.chart.scroll import ChartScroll
from game.names import printable


@dataclass(frozen=True)
class Chart:
    """One playable dance-single chart, with its notes already in seconds.

    ``timing`` is the chart's :class:`game.chart.timing.TimingMap` (per-chart
    timing in .ssc files), used for display (beat <-> seconds) only.
    ``unsupported`` lists note types that were dropped, e.g. ``["lift x3"]``. ``scroll`` holds the chart's
    #SCROLLS and #SPEEDS (.ssc), which move the arrows but not the judging.
    """

    difficulty: str  # Beginner, Easy, Medium, Hard, Challenge, Edit
    meter: int
    description: str
    notes: NoteTrack
    timing: object  # TimingMap; typed loosely to keep this module import-light
    unsupported: tuple[str, ...] = ()
    scroll: ChartScroll = field(default_factory=ChartScroll)


@dataclass(frozen=True)
class Song:
    """A song folder: metadata, the audio file and its dance-single charts.

    ``folder`` and the paths are as the file system gave them (a name that is not UTF-8 keeps its bytes as
    lone surrogates, so files open and score keys stay exact); the text shown (``title``, ``artist``,
    ``warnings``, ``display_name``) is made printable once, here.
    """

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
    display_name: str = field(init=False, repr=False, compare=False)  # the folder name, printable

    def __post_init__(self) -> None:
        object.__setattr__(self, "title", printable(self.title))
        object.__setattr__(self, "artist", printable(self.artist))
        object.__setattr__(self, "warnings", tuple(printable(w) for w in self.warnings))
        object.__setattr__(self, "display_name", printable(self.folder.name))

    @property
    def name(self) -> str:
        """The song's folder name as the file system has it, used to match ``--song`` and in score keys."""
        return self.folder.name


@dataclass(frozen=True)
class BrokenSong:
    """A song folder that could not be loaded, and why (one clear line)."""

    folder: Path
    reason: str  # made printable, as the folder's ``display_name``
    display_name: str = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "reason", printable(self.reason))
        object.__setattr__(self, "display_name", printable(self.folder.name))
