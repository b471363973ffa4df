"""Song select's wheel: the songs a search leaves, in the order of the sort chosen, in sections with a header row.

The library's own order is by pack (the folder holding a song's folder), then title: the "Pack" sort keeps it and
makes each pack a section. The other sorts (as StepMania's sort menu has them) make sections of their own: the
first letter of the title or the artist, BPM in tens (of the highest BPM), the highest meter of the song's
charts, the day of the latest play kept in the score book. A search keeps the songs whose title or artist holds
every word typed (case-insensitive). GL-free: the screen draws what this builds.
"""

from __future__ import annotations

import bisect
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime
from typing import TYPE_CHECKING

from game.names import printable

if TYPE_CHECKING:
    from game.chart.library import SongKey
    from game.chart.song import Song

__all__ = ["SORTS", "SORT_NAMES", "Wheel", "build_wheel", "haystacks"]

SORTS = ("pack", "title", "artist", "bpm", "level", "recent")
SORT_NAMES = {"pack": "Pack", "title": "Title", "artist": "Artist", "bpm": "BPM", "level": "Difficulty",
              "recent": "Recently played"}
NO_PACK = "Songs"  # the section of songs lying right in a songs folder (no pack folder)


@dataclass(frozen=True)
class Wheel:
    """The songs shown, in order, and their sections: section ``k`` is ``labels[k]`` and starts at song
    ``starts[k]``. ``rows`` is what the wheel draws, in order: a song's place in ``songs`` (>= 0), or a header
    (``-1 - k`` for section ``k``)."""

    songs: list[Song] = field(default_factory=list)
    labels: list[str] = field(default_factory=list)
    starts: list[int] = field(default_factory=list)
    rows: list[int] = field(default_factory=list)

    def section_of(self, place: int) -> int:
        """The section of the song at ``place``."""
        return max(0, bisect.bisect_right(self.starts, place) - 1)

    def row_of(self, place: int) -> int:
        """The row of the song at ``place`` (its section's header and those before it come first)."""
        return place + bisect.bisect_right(self.starts, place)

    def size_of(self, section: int) -> int:
        """How many songs section ``section`` holds."""
        end = self.starts[section + 1] if section + 1 < len(self.starts) else len(self.songs)
        return end - self.starts[section]

    def next_section(self, place: int, step: int) -> int:
        """The place of the first song of the next section (``step`` 1) or of this one, else the one before
        (``step`` -1, as StepMania's previous-group key goes), wrapping around."""
        if not self.songs:
            return 0
        k = self.section_of(place)
        if step < 0 and self.starts[k] != place:
            return self.starts[k]
        return self.starts[(k + (1 if step > 0 else -1)) % len(self.starts)]

    def place_of(self, song: Song | None) -> int | None:
        """Where ``song`` (that very object) is among the songs shown, or None."""
        return next((i for i, s in enumerate(self.songs) if s is song), None) if song is not None else None


def haystacks(songs: Sequence[Song]) -> list[str]:
    """What a search looks in, for each song: its title and artist, case-folded."""
    return [f"{song.title}\n{song.artist}".casefold() for song in songs]


def build_wheel(songs: Sequence[Song], keys: Sequence[SongKey], sort: str = "pack", query: str = "",
                hay: Sequence[str] | None = None, played: Mapping[str, datetime] | None = None) -> Wheel:
    """The wheel of ``songs`` (in library order, ``keys`` their ``library_key``s), searched for ``query`` (its
    words, in ``hay``: ``haystacks(songs)``) and sorted by ``sort`` (one of ``SORTS``; ``played``: song ->
    latest play, keyed ``"<pack>/<song folder>"``)."""
    order = list(range(len(songs)))
    words = query.casefold().split()
    if words:
        hay = hay if hay is not None else haystacks(songs)
        order = [i for i in order if all(word in hay[i] for word in words)]
    key, group, label = _SORTS[sort](songs, keys, played or {})
    if key is not None:
        order.sort(key=key)
    shown = [songs[i] for i in order]
    labels: list[str] = []
    starts: list[int] = []
    last: object = object()
    for place, i in enumerate(order):
        here = group(i)
        if here != last:
            last = here
            labels.append(label(i))
            starts.append(place)
    rows: list[int] = []
    for k, start in enumerate(starts):
        rows.append(-1 - k)
        rows.extend(range(start, starts[k + 1] if k + 1 < len(starts) else len(shown)))
    return Wheel(shown, labels, starts, rows)


Key = Callable[[int], object] | None
Group = Callable[[int], object]
Label = Callable[[int], str]
Sort = tuple[Key, Group, Label]  # the sort key of song i (None: the library's order), its section, its label


def _by_pack(songs: Sequence[Song], keys: Sequence[SongKey], played: Mapping[str, datetime]) -> Sort:
    def label(i: int) -> str:
        return printable(songs[i].folder.parent.name) if keys[i][0] else NO_PACK

    return None, (lambda i: keys[i][0]), label  # the library is in this order already


def _letter(text: str, empty: str) -> str:
    first = text.strip()[:1].upper()
    if not first:
        return empty
    return "0-9" if first.isdigit() else first if first.isalpha() else "#"


def _by_title(songs: Sequence[Song], keys: Sequence[SongKey], played: Mapping[str, datetime]) -> Sort:
    letters = [_letter(song.title, "#") for song in songs]
    return (lambda i: keys[i][1:]), letters.__getitem__, letters.__getitem__


def _by_artist(songs: Sequence[Song], keys: Sequence[SongKey], played: Mapping[str, datetime]) -> Sort:
    artists = [song.artist.strip().casefold() for song in songs]
    letters = [_letter(song.artist, "Unknown artist") for song in songs]
    return (lambda i: (artists[i] == "", artists[i], keys[i][1:])), letters.__getitem__, letters.__getitem__


def _by_bpm(songs: Sequence[Song], keys: Sequence[SongKey], played: Mapping[str, datetime]) -> Sort:
    def tens(i: int) -> int:
        hi = songs[i].bpm_range[1]
        return -1 if hi <= 0 else int(hi // 10 * 10)

    def label(i: int) -> str:
        ten = tens(i)
        return "BPM unknown" if ten < 0 else f"{ten}-{ten + 9} BPM"

    return (lambda i: (songs[i].bpm_range[1], songs[i].bpm_range[0], keys[i][1:])), tens, label


def top_meter(song: Song) -> int:
    """The highest meter of a song's charts (its "difficulty" in the sort)."""
    return max((chart.meter for chart in song.charts), default=0)


def _by_level(songs: Sequence[Song], keys: Sequence[SongKey], played: Mapping[str, datetime]) -> Sort:
    meters = [top_meter(song) for song in songs]
    return (lambda i: (meters[i], keys[i][1:])), meters.__getitem__, lambda i: f"Level {meters[i]}"


def song_key(song: Song) -> str:
    """How the score book names a song: ``"<pack>/<song folder>"``."""
    return f"{song.folder.parent.name}/{song.folder.name}"


def _by_recent(songs: Sequence[Song], keys: Sequence[SongKey], played: Mapping[str, datetime]) -> Sort:
    when = [played.get(song_key(song)) for song in songs] if played else [None] * len(songs)
    days = [None if at is None else at.astimezone().date().isoformat() for at in when]

    def key(i: int) -> object:
        at = when[i]
        return (1, 0.0) if at is None else (0, -at.timestamp())  # the latest first; the others keep their order

    return key, days.__getitem__, lambda i: "Not played yet" if days[i] is None else f"Played {days[i]}"


_SORTS: dict[str, Callable[[Sequence[Song], Sequence[SongKey], Mapping[str, datetime]], Sort]] = {
    "pack": _by_pack, "title": _by_title, "artist": _by_artist, "bpm": _by_bpm, "level": _by_level,
    "recent": _by_recent}
