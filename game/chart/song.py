"""GL-free song and chart records, as the loader returns them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from game.chart.notes import NoteCounts, NoteTrack, notes_digest
from game.chart.scroll import ChartScroll
from game.names import printable


class ChartSource(Protocol):
    """Where a listed chart reads its notes from: ``chart(index, digest)`` is the song's chart ``index`` as read
    now, or SongLoadError when that chart's notes no longer have this digest."""

    def chart(self, index: int, digest: str) -> Chart: ...


class Chart:
    """One playable dance-single chart, with its notes already in seconds.

    ``timing`` is the chart's :class:`game.chart.timing.TimingMap` (per-chart
    timing in .ssc files), used for display (beat <-> seconds) only.
    ``unsupported`` lists note types that were dropped, e.g. ``["lift x3"]``. ``scroll`` holds the chart's
    #SCROLLS and #SPEEDS (.ssc), which move the arrows but not the judging.

    A chart listed from the song cache (:meth:`listed`) has only what the song wheel shows (``counts``,
    ``digest``): its notes, timing and scroll are read from the simfile by its source when first asked for
    (``load``), which raises ``SongLoadError`` when the file no longer holds this chart. Charts compare by identity.
    """

    def __init__(self, difficulty: str, meter: int, description: str, notes: NoteTrack,
                 timing: object = None, unsupported: tuple[str, ...] = (), scroll: ChartScroll | None = None) -> None:
        self.difficulty = difficulty  # Beginner, Easy, Medium, Hard, Challenge, Edit
        self.meter = meter
        self.description = description
        self.unsupported = tuple(unsupported)
        self._body = (notes, timing, scroll if scroll is not None else ChartScroll())
        self._counts: NoteCounts | Sequence[int] | None = None
        self._digest: str | None = None
        self._source: ChartSource | None = None
        self._index = 0

    @classmethod
    def listed(cls, difficulty: str, meter: int, description: str, unsupported: tuple[str, ...],
               counts: Sequence[int], digest: str, source: ChartSource, index: int) -> Chart:
        """A chart as the song cache lists it (the caller checked the fields): ``counts`` are NoteCounts' fields
        in order; the notes come from ``source.chart(index, digest)`` when first needed."""
        chart = cls.__new__(cls)
        chart.__dict__.update(difficulty=difficulty, meter=meter, description=description, unsupported=unsupported,
                              _body=None, _counts=counts, _digest=digest, _source=source, _index=index)
        return chart

    def __repr__(self) -> str:
        return f"Chart({self.difficulty} {self.meter}, {self.counts.notes} notes{'' if self.loaded else ', listed'})"

    @property
    def loaded(self) -> bool:
        """Whether the notes are in memory (a listed chart's are read on first use)."""
        return self._body is not None

    def load(self) -> Chart:
        """Read the notes now if they are not in memory (SongLoadError, one line, when the simfile changed)."""
        if self._body is None:
            full = self._source.chart(self._index, self._digest)  # type: ignore[union-attr, arg-type]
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
        if not isinstance(self._counts, NoteCounts):
            self._counts = NoteCounts.of(self.notes) if self._counts is None else NoteCounts(*self._counts)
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
    sample_start: float  # the music preview, as StepMania places it (game.chart.preview_window)
    sample_length: float
    stage: str | None  # the song's default stage (#CAM2DANCESTAGE or None)
    charts: tuple[Chart, ...] = field(default=())
    warnings: tuple[str, ...] = ()
    banner: Path | None = None  # #BANNER when the file is there, else the folder's banner (game.chart.song_images)
    background: Path | None = None  # #BACKGROUND, else the folder's background image, as for the banner
    display_name: str = field(init=False, repr=False, compare=False)  # the folder name, printable

    def __post_init__(self) -> None:
        object.__setattr__(self, "title", printable(self.title))
        object.__setattr__(self, "artist", printable(self.artist))
        object.__setattr__(self, "warnings", tuple(printable(w) for w in self.warnings))
        object.__setattr__(self, "display_name", printable(self.folder.name))

    @classmethod
    def listed(cls, **fields: object) -> Song:
        """A song as the song cache lists it: every field given, the text already printable (it was made so when
        the song was read), so only the folder's shown name is made here."""
        song = cls.__new__(cls)
        song.__dict__.update(fields, display_name=printable(fields["folder"].name))  # type: ignore[attr-defined]
        return song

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
