"""Bundled content: the synthesized songs shipped in ``assets/songs/Cam2Dance``.

Names are loaded on first use, so importing the package stays light and
``python -m game.content.songs`` runs the builder without importing it twice.
"""

from __future__ import annotations

from typing import Any

__all__ = ["DEFAULT_OUT_DIR", "build_song", "build_songs"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from game.content import songs

        return getattr(songs, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
