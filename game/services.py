"""What the screens share, built once in ``main()``: settings, songs, audio, user folders."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import platformdirs

if TYPE_CHECKING:
    from game.audio.music import MusicPlayer
    from game.chart.song import BrokenSong, Song
    from game.config import Settings

APP_NAME = "cam2dance"


@dataclass(frozen=True)
class UserDirs:
    """Where the player's settings and saved data live."""

    config: Path
    data: Path

    @staticmethod
    def default() -> UserDirs:
        return UserDirs(
            config=Path(platformdirs.user_config_dir(APP_NAME)),
            data=Path(platformdirs.user_data_dir(APP_NAME)),
        )

    @property
    def settings_file(self) -> Path:
        return self.config / "settings.toml"


@dataclass
class Services:
    """Shared state of one game run (no module-level state anywhere)."""

    settings: Settings
    dirs: UserDirs
    songs: list[Song] = field(default_factory=list)
    song_roots: list[Path] = field(default_factory=list)  # the songs folders scanned (packs are named from them)
    broken: list[BrokenSong] = field(default_factory=list)
    music: MusicPlayer | None = None
    messages: list[str] = field(default_factory=list)
    cameras: bool = False  # two cameras were found at start-up: play with the stereo foot tracker

    def load_songs(self, roots: list[Path]) -> None:
        """Scan the songs folders ``roots`` (that exist) into ``songs`` and ``broken``; the roots are kept, as
        a song added later is sorted by the pack they give it."""
        from game.chart.library import scan_songs

        self.song_roots = [root for root in roots if root.is_dir()]
        self.songs, self.broken = scan_songs(self.song_roots)

    def warn(self, message: str) -> None:
        """Record and print one clear line for the player."""
        self.messages.append(message)
        print(message)
