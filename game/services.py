"""What the screens share, built once in ``main()``: settings, songs, audio, user folders."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import platformdirs

if TYPE_CHECKING:
    from game.audio.music import MusicPlayer
    from game.chart.library import LibraryScan, SongKey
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
    scan: LibraryScan | None = None  # the song scan still filling ``songs`` (None: done)
    song_keys: list[SongKey] = field(default_factory=list)  # where each of ``songs`` sorts (library_key)
    generation: int = 0  # counts the changes to ``songs`` and ``broken`` (a screen holding an index re-finds it)
    pads: PadRegistry = field(default_factory=lambda: _pad_registry())  # the dance pads and gamepads connected
    _bindings: tuple[tuple[str, int], KeyBindings] | None = field(default=None, init=False, repr=False)

    def bindings(self) -> KeyBindings:
        """The player's key and pad bindings, plus the d-pads of connected pads SDL recognises where the player
        bound no pad; made again only when the bindings or the pads change (pad input asks for every event)."""
        from game.config import key_bindings

        key = (repr(self.settings.bindings), self.pads.generation)
        if self._bindings is None or self._bindings[0] != key:
            self._bindings = (key, key_bindings(self.settings).with_pads(*self.pads.suggested_bindings()))
        return self._bindings[1]

    @property
    def song_cache(self) -> Path:
        from game.chart.song_cache import CACHE_FILE

        return self.dirs.data / CACHE_FILE

    def load_songs(self, roots: list[Path], background: bool = False) -> None:
        """Scan the songs folders ``roots`` (that exist) into ``songs`` and ``broken`` through the song cache; the
        roots are kept, as a song added later is sorted by the pack they give it. ``background``: the scan runs in
        a thread and ``poll_songs`` (the app calls it every frame) moves what it found in, songs in order."""
        from game.chart.library import LibraryScan

        self.song_roots = [root for root in roots if root.is_dir()]
        self.songs, self.broken, self.song_keys = [], [], []
        self.scan = LibraryScan(self.song_roots, self.song_cache)
        if background:
            self.scan.start()
        else:
            self.scan.run()
            self.poll_songs()

    def poll_songs(self) -> bool:
        """Move the songs the scan found since the last call into ``songs`` (in library order) and ``broken``;
        True when anything changed. Once the scan is over its cache problems are said (one line each)."""
        scan = self.scan
        if scan is None:
            return False
        finished = scan.progress.finished  # before take: nothing found after this is left behind
        pairs, broken = scan.take()
        if pairs:
            have = {song.folder for song in self.songs}
            keyed = [*zip(self.keys(), self.songs, strict=True), *(p for p in pairs if p[1].folder not in have)]
            keyed.sort(key=lambda item: item[0])
            self.song_keys = [key for key, _ in keyed]
            self.songs[:] = [song for _, song in keyed]
        if broken:
            self.broken.extend(broken)
            self.broken.sort(key=lambda b: str(b.folder).casefold())
        if finished:
            self.scan = None
            for line in scan.warnings:
                self.warn(line)
        if pairs or broken:
            self.generation += 1
        return bool(pairs or broken)

    def stop_scan(self) -> None:
        """End a background scan early (the game quits): what it read so far is in the cache."""
        if self.scan is not None:
            self.scan.stop()

    def put_song(self, found: Song | BrokenSong) -> int | None:
        """Put a song read again (or anew) in the lists, in place of what was listed from its folder; its index
        in ``songs``, or None when it is broken."""
        import bisect

        from game.chart.library import library_key, pack_of
        from game.chart.song import BrokenSong

        folder = found.folder.resolve()
        keys = self.keys()
        keep = [i for i, song in enumerate(self.songs) if song.folder.resolve() != folder]
        self.songs[:] = [self.songs[i] for i in keep]
        self.song_keys = [keys[i] for i in keep]
        self.broken[:] = [b for b in self.broken if b.folder.resolve() != folder]
        self.generation += 1
        if isinstance(found, BrokenSong):
            self.broken.append(found)
            self.broken.sort(key=lambda b: str(b.folder).casefold())
            return None
        key = library_key(found, pack_of(found.folder, self.song_roots))
        index = bisect.bisect_right(self.song_keys, key)
        self.songs.insert(index, found)
        self.song_keys.insert(index, key)
        return index

    def keys(self) -> list[SongKey]:
        """Where each of ``songs`` sorts (``song_keys``), made again when ``songs`` was set without them."""
        if len(self.song_keys) != len(self.songs):
            from game.chart.library import library_key, pack_of

            self.song_keys = [library_key(song, pack_of(song.folder, self.song_roots)) for song in self.songs]
        return self.song_keys

    def read_song(self, folder: Path) -> int | None:
        """Read the song folder again (its cache row too) and put it in the lists (``put_song``)."""
        from game.chart.library import read_song

        problems: list[str] = []
        found = read_song(folder, self.song_roots, self.song_cache, problems)
        for line in problems:
            self.warn(line)
        return self.put_song(found)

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
