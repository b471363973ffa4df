"""GL-free song and chart records, as the loader returns them."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from game.chart.notes import NoteCounts, NoteTrack, notes_digest
from game.chart.scroll import ChartScroll
from game.names import printable


class Chart:
    """One playable dance-single chart, with its notes already in seconds.

    ``timing`` is the chart's :class:`game.chart.timing.TimingMap` (per-chart
    timing in .ssc files), used for display (beat <-> seconds) only.
    ``unsupported`` lists note types that were dropped, e.g. ``["lift x3"]``. ``scroll`` holds the chart's
    #SCROLLS and #SPEEDS (.ssc), which move the arrows but not the judging.

    A chart listed from the song cache has only what the song wheel shows (``counts``, ``digest``): its notes,
    timing and scroll are read from the simfile by ``source`` when first asked for (``load``), which raises
    ``SongLoadError`` when the file no longer holds this chart. Charts compare by identity.
    """

    def __init__(self, difficulty: str, meter: int, description: str, notes: NoteTrack | None = None,
                 timing: object = None, unsupported: tuple[str, ...] = (), scroll: ChartScroll | None = None, *,
                 counts: NoteCounts | None = None, digest: str | None = None,
                 source: Callable[[], Chart] | None = None) -> None:
        if notes is None and source is None:
            raise ValueError("a chart needs its notes or a source to read them from")
        self.difficulty = difficulty  # Beginner, Easy, Medium, Hard, Challenge, Edit
        self.meter = meter
        self.description = description
        self.unsupported = tuple(unsupported)
        self._body = None if notes is None else (notes, timing, scroll if scroll is not None else ChartScroll())
        self._counts = counts
        self._digest = digest
        self._source = source

    def __repr__(self) -> str:
        return f"Chart({self.difficulty} {self.meter}, {self.counts.notes} notes{'' if self.loaded else ', listed'})"

    @property
    def loaded(self) -> bool:
        """Whether the notes are in memory (a listed chart's are read on first use)."""
        return self._body is not None

    def load(self) -> Chart:
        """Read the notes now if they are not in memory (SongLoadError, one line, when the simfile changed)."""
        if self._body is None:
            full = self._source()  # type: ignore[misc]
            self._body = (full.notes, full.timing, full.scroll)
        return self

    @property
    def notes(self) -> NoteTrack:
        return self.load()._body[0]  # type: ignore[index]

    @property
    def timing(self) -> object:  # TimingMap; typed loosely to keep this module import-light
        return self.load()._body[1]  # type: ignore[index]

    @property
    def scroll(self) -> ChartScroll:
        return self.load()._body[2]  # type: ignore[index]

    @property
    def counts(self) -> NoteCounts:
        """How many notes of each kind (from the cache, or counted from the notes)."""
        if self._counts is None:
            self._counts = NoteCounts.of(self.notes)
        return self._counts

    @property
    def digest(self) -> str:
        """Hex SHA-1 of the notes (:func:`notes_digest`): it changes whenever the steps change."""
        if self._digest is None:
            self._digest = notes_digest(self.notes)
        return self._digest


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
    banner: Path | None = None  # #BANNER when the file is there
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
