"""GL-free chart data: songs, charts, notes, timing (beat <-> seconds) and StepMania simfile loading.

The timing, loader and library names are imported on first use: they pull in ``simfile``, whose
``fs`` dependency costs ~0.2 s at import, which code that only needs ``game.chart.notes`` (the
judge, the renderer) should not pay.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from game.chart.notes import PANEL_NAMES, PANELS, NoteKind, NoteTrack
from game.chart.song import BrokenSong, Chart, Song

if TYPE_CHECKING:
    from game.chart.library import find_song, scan_songs
    from game.chart.loader import SongLoadError, load_song
    from game.chart.timing import TimingMap

_LAZY = {
    "TimingMap": "game.chart.timing",
    "SongLoadError": "game.chart.loader",
    "load_song": "game.chart.loader",
    "find_song": "game.chart.library",
    "scan_songs": "game.chart.library",
}

__all__ = [
    "PANELS",
    "PANEL_NAMES",
    "BrokenSong",
    "Chart",
    "NoteKind",
    "NoteTrack",
    "Song",
    "SongLoadError",
    "TimingMap",
    "find_song",
    "load_song",
    "scan_songs",
]


def __getattr__(name: str) -> object:
    """Import the lazily exported names on first access (PEP 562)."""
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
