"""Music playback over ``pygame.mixer.music`` and the song clock that follows it.

pygame's ``music.get_pos()`` counts the milliseconds of audio handed to the
device since the last ``play()`` (it does not include ``play(start=...)``'s
offset, so :meth:`MusicPlayer.raw_position_s` adds it back), interpolated
between mixer callbacks with SDL's millisecond tick counter; it returns -1
once the music has ended or stopped. Audio handed to the device is heard about
one buffer later: that is :attr:`MusicPlayer.output_latency_s`.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from typing import Any

from game.audio.clock import GET_POS_TRUNCATION_S, AudioClock
from game.names import native_path
from game.quiet import c_stderr_kept

DEFAULT_FREQUENCY = 44100
# 1024 frames (23 ms at 44.1 kHz): small enough to keep latency low (and it is compensated),
# large enough not to underrun on a busy 2-core machine; the SDL dummy driver also keeps
# time best at this size (512 runs it ~4% fast).
DEFAULT_BUFFER_FRAMES = 1024


class MusicError(Exception):
    """A music file that cannot be played; the message names the file and the problem."""


class MusicPlayer:
    """The song's music stream; with no audio device ``available`` is False and every call is a no-op."""

    def __init__(
        self, music: Any | None, frequency: int, buffer_frames: int, message: str | None = None
    ) -> None:
        self._music = music  # the pygame.mixer.music module, or None when silent
        self.frequency = frequency
        self.buffer_frames = buffer_frames
        self.message = message  # why there is no sound, when there is none
        self.loaded: str | None = None  # the music file loaded last, None when the last load failed
        self._start_s = 0.0

    @classmethod
    def open(
        cls, frequency: int = DEFAULT_FREQUENCY, buffer_frames: int = DEFAULT_BUFFER_FRAMES
    ) -> MusicPlayer:
        """Initialise the mixer; on failure (no sound device) return a silent player with a clear message."""
        import pygame  # lazy: importing this module must not need pygame's audio

        try:
            with c_stderr_kept("SDL audio"):  # ALSA's ten lines on a machine without a sound card: ours is one
                pygame.mixer.init(frequency=frequency, size=-16, channels=2, buffer=buffer_frames)
            actual = pygame.mixer.get_init()
            if not actual:
                raise pygame.error("mixer did not initialise")
        except pygame.error as e:
            driver = os.environ.get("SDL_AUDIODRIVER", "default")
            message = f"no audio device (SDL audio driver {driver!r}: {e}); the game runs silent"
            return cls(None, frequency, buffer_frames, message)
        return cls(pygame.mixer.music, int(actual[0]), buffer_frames)

    @property
    def available(self) -> bool:
        """Whether music is actually played."""
        return self._music is not None

    @property
    def output_latency_s(self) -> float:
        """How long audio handed to the device takes to be heard: one buffer (0 when silent)."""
        return self.buffer_frames / self.frequency if self.available else 0.0

    @property
    def busy(self) -> bool:
        """Whether music is playing (False after it ends, when paused on some drivers, and when silent)."""
        return self.available and bool(self._music.get_busy())

    def load(self, path: str | os.PathLike[str]) -> None:
        """Load a music file (OGG, MP3, WAV, ...); raises :class:`MusicError` if it cannot be decoded."""
        if not self.available:
            return
        import pygame

        self.loaded = None
        try:
            self._music.load(native_path(path))  # the real bytes of a name that is not UTF-8
        except (pygame.error, OSError) as e:
            raise MusicError(f"{path}: cannot load music: {e}") from None
        self.loaded = os.fspath(path)

    def for_song(self, path: str | os.PathLike[str] | None) -> MusicPlayer:
        """This player when ``path`` is the music it has loaded, else a silent one (song time then runs on the
        monotonic clock): a song whose music failed to load, or that has none, never waits for music that will
        not start, nor plays the last song's."""
        if self.available and path is not None and self.loaded == os.fspath(path):
            return self
        return MusicPlayer(None, self.frequency, self.buffer_frames, self.message or "no music for this song")

    def play(self, start_s: float = 0.0) -> None:
        """Play the loaded music from ``start_s`` seconds."""
        self._start_s = float(start_s)
        if self.available:
            self._music.play(loops=0, start=self._start_s)

    def pause(self) -> None:
        """Pause the music (``get_pos`` stands still while paused)."""
        if self.available:
            self._music.pause()

    def resume(self) -> None:
        """Continue paused music."""
        if self.available:
            self._music.unpause()

    def stop(self) -> None:
        """Stop the music; ``raw_position_s`` is None afterwards."""
        if self.available:
            self._music.stop()

    def set_volume(self, volume: float) -> None:
        """Music volume, 0..1 (clamped); it lasts across loads."""
        if self.available:
            self._music.set_volume(min(1.0, max(0.0, float(volume))))

    def raw_position_s(self) -> float | None:
        """Start offset + ``get_pos()``/1000: the position handed to the device; None if not playing."""
        if not self.available:
            return None
        ms = self._music.get_pos()
        return None if ms < 0 else self._start_s + ms / 1000.0

    def close(self) -> None:
        """Stop and shut the mixer down; the player is silent afterwards."""
        if self.available:
            import pygame

            self._music.stop()
            pygame.mixer.quit()
            self._music = None


def apply_volume(music: MusicPlayer | None, volume: float) -> None:
    """Set the music volume (0..1) of a player that has sound."""
    if music is not None:
        music.set_volume(volume)


class AudioSongClock:
    """Song time that follows the music actually heard (or the monotonic clock when silent): a
    ``game.clock.Clock``.

    ``start(t)`` with a negative ``t`` counts a lead-in on the monotonic clock
    and starts the music when the song time reaches zero, so notes can begin
    right at the start of the music.

    pygame's position is unreliable for a moment at two points, so it is not
    used then: after ``play()`` until the first buffer has been handed to the
    device (song time waits at the start position meanwhile, as the music has
    not begun), and for two buffers after ``unpause()``, whose first reading
    still counts the pause as playing time.
    """

    def __init__(
        self,
        player: MusicPlayer,
        *,
        user_offset_ms: float = 0.0,
        monotonic: Callable[[], float] = time.perf_counter,  # the timebase input events are stamped on
        clock: AudioClock | None = None,
    ) -> None:
        self.player = player
        self._mono = monotonic
        self.clock = clock if clock is not None else AudioClock()
        # get_pos reads low by its truncation on average: less latency compensates.
        bias = GET_POS_TRUNCATION_S if player.available else 0.0
        self.clock.latency_s = player.output_latency_s - bias
        self.clock.user_offset_ms = user_offset_ms
        self._waiting = False  # in the lead-in, music not started yet
        self._priming: float | None = None  # music started from here, first buffer not handed yet
        self._ignore_until = -math.inf  # monotonic time before which readings are not trusted
        self._paused = False  # by pause()
        self._stopped = True  # before start() and after stop()
        self.clock.pause(self._mono())  # frozen until start()

    @property
    def user_offset_ms(self) -> float:
        """The player's global offset in ms (positive = notes later); may be changed while playing."""
        return self.clock.user_offset_ms

    @user_offset_ms.setter
    def user_offset_ms(self, value: float) -> None:
        self.clock.user_offset_ms = value

    def start(self, start_s: float = 0.0) -> None:
        """Play from music position ``start_s`` (a seek when playing); song time follows what is heard."""
        self.clock.reset(self._mono(), start_s)
        self._waiting = start_s < 0
        self._priming = None
        self._paused = self._stopped = False
        if self._waiting:
            self.player.stop()  # a seek back into the lead-in: silence until zero
        else:
            self._play(start_s)

    def pause(self) -> None:
        """Pause music and song time together."""
        self.player.pause()
        self.clock.pause(self._mono())
        self._paused = True

    def resume(self) -> None:
        """Resume music and song time together."""
        if not self._paused or self._stopped:
            return
        self._paused = False
        self.player.resume()
        mono = self._mono()
        if self._priming is None:  # (while priming, song time waits for the music anyway)
            self.clock.resume(mono)
        self._ignore_until = mono + 2 * self.player.output_latency_s

    def stop(self) -> None:
        """Stop the music; the song time stays where it was."""
        self.player.stop()
        self.clock.pause(self._mono())
        self._waiting = False
        self._priming = None
        self._stopped = True

    def now(self) -> float:
        """The current song time in seconds."""
        mono = self._mono()
        if not (self._paused or self._stopped):
            self._follow(mono)
        return self.clock.now(mono)

    def at(self, stamp: float) -> float:
        """Song time at the earlier instant ``stamp`` of the clock's monotonic timer (an input event's stamp):
        the time now less what has passed since, at the music's rate (still while paused or stopped)."""
        now = self.now()
        if self.clock.paused:  # paused, stopped, or waiting for the music's first buffer
            return now
        return now - self.clock.rate * max(0.0, self._mono() - stamp)

    def _follow(self, mono: float) -> None:
        """Feed the clock: start the music after a lead-in, wait for it to begin, then observe it."""
        if self._waiting:
            if (pos := self.clock.position(mono)) >= 0.0:
                self._waiting = False
                self._play(pos)
        elif (raw := self.player.raw_position_s()) is not None:
            if self._priming is not None:
                if raw >= self._priming + self.player.output_latency_s:
                    self._priming = None
                    self.clock.reset(mono, raw)  # the music has begun: run from what was handed over
            elif mono >= self._ignore_until:
                self.clock.observe(mono, raw)

    def _play(self, pos: float) -> None:
        """Start the music at ``pos``; with sound, hold song time there until the first buffer is out."""
        self.player.play(pos)
        if self.player.available:
            self.clock.pause(self._mono())
            self._priming = pos
