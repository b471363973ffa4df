"""What the screens share, built once in ``main()``: settings, songs, audio, user folders."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import platformdirs

if TYPE_CHECKING:
    from game.audio.music import MusicPlayer
    from game.chart.song import BrokenSong, Song
    from game.clock import Clock
    from game.config import Settings
    from game.input.keyboard import KeyBindings
    from game.input.pads import PadRegistry

# (music, user offset in ms) -> the song clock of a live play, a calibration or a watched replay
SongClockFactory = Callable[["MusicPlayer | None", float], "Clock"]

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
    song_clocks: SongClockFactory | None = None  # None: the music's clock; a scripted run (the tour) hands its own
    pads: PadRegistry = field(default_factory=lambda: _pad_registry())  # the dance pads and gamepads connected

    def bindings(self) -> KeyBindings:
        """The player's key and pad bindings, plus the d-pads of connected pads SDL recognises where the player
        bound no pad."""
        from game.config import key_bindings

        return key_bindings(self.settings).with_pads(*self.pads.suggested_bindings())

    def load_songs(self, roots: list[Path]) -> None:
        """Scan the songs folders ``roots`` (that exist) into ``songs`` and ``broken``; the roots are kept, as
        a song added later is sorted by the pack they give it."""
        from game.chart.library import scan_songs

        self.song_roots = [root for root in roots if root.is_dir()]
        self.songs, self.broken = scan_songs(self.song_roots)

    def song_clock(self, music: MusicPlayer | None, user_offset_ms: float) -> Clock:
        """The clock song time is counted on in live play, calibration and watched replays: the music's
        (the monotonic clock when silent), unless ``song_clocks`` hands another."""
        if self.song_clocks is not None:
            return self.song_clocks(music, user_offset_ms)
        from game.audio.music import AudioSongClock, MusicPlayer

        return AudioSongClock(music or MusicPlayer(None, 44100, 1024), user_offset_ms=user_offset_ms)

    def warn(self, message: str) -> None:
        """Record and print one clear line for the player."""
        self.messages.append(message)
        print(message)


def _pad_registry() -> PadRegistry:
    from game.input.evdev_pads import find_twin
    from game.input.pads import PadRegistry  # pygame: loaded when a run's services are made, not on import

    return PadRegistry(twin=find_twin)
