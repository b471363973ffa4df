"""Where the project's own files live (one place for every ``assets/`` and ``shaders/`` path), and one rule for
every file a user's data names relative to its folder: simfiles and their audio, models and their textures
and material libraries, stage assets.

A name is refused when it holds a NUL, is absolute (``/x``, ``C:\\x``), cannot be resolved (a symlink loop),
or resolves -- through ``..`` or a symlink anywhere on the way -- to a place outside the folder. Backslashes
count as separators, as in files written on Windows. Callers wrap the reason into their own error.
"""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["ASSETS", "AUTOCHART_SONGS", "BUNDLED_SONGS", "BUNDLED_STAGES", "GENERATED_SONGS", "MODELS",
           "PROJECT_ROOT", "RAMPS", "SHADERS", "SYNC_SONG_DIR", "TEXTURES", "PathRefused", "inside"]

PROJECT_ROOT = Path(__file__).resolve().parent.parent
SHADERS = PROJECT_ROOT / "shaders"
ASSETS = PROJECT_ROOT / "assets"
BUNDLED_SONGS = ASSETS / "songs"  # always scanned, beside the player's own songs folders
GENERATED_SONGS = BUNDLED_SONGS / "Cam2Dance"  # the synthesizer's songs (game.content.songs)
AUTOCHART_SONGS = BUNDLED_SONGS / "Autochart"  # where autochart writes the songs it makes
BUNDLED_STAGES = ASSETS / "stages"
MODELS = ASSETS / "models"
TEXTURES = ASSETS / "textures"
FONTS = ASSETS / "fonts"
UI_FONT = FONTS / "DejaVuSansCondensed-Bold.ttf"  # evenly spaced at small sizes (pygame's own is not)
RAMPS = TEXTURES / "ramps"
SYNC_SONG_DIR = ASSETS / "calibration"  # the sync calibration's click track


class PathRefused(ValueError):
    """A name that may not be used; the message is the reason, e.g. ``"leads outside the song folder"``."""


def inside(folder: Path, name: str, where: str) -> Path:
    """``folder / name`` resolved, when it stays inside ``folder``; else PathRefused naming ``where``."""
    relative = name.replace("\\", "/")
    if "\0" in relative:
        raise PathRefused("contains a NUL character")
    if Path(relative).is_absolute() or re.match(r"^[A-Za-z]:/", relative):
        raise PathRefused(f"is absolute (an absolute path leads outside {where})")
    try:
        target = (folder / relative).resolve()
        base = folder.resolve()
    except (OSError, RuntimeError) as exc:  # a symlink loop, a name too long for the file system
        raise PathRefused(f"cannot be resolved ({exc})") from None
    if not target.is_relative_to(base):
        raise PathRefused(f"leads outside {where}")
    return target
