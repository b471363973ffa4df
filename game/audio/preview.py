"""Song select's music preview: the highlighted song's sample, started once the highlight rests, faded and looped.

As StepMania's ScreenSelectMusic plays it (src/ScreenSelectMusic.cpp, ``CheckBackgroundRequests``): the sample
starts ``SampleMusicDelay`` seconds after the wheel stopped on a song (0.25 in the _fallback theme's metrics,
so scrolling past songs plays none of them), from the song's sample start, for its sample length, looped
(``SampleMusicLoops=true``), fading out over the last ``SampleMusicFadeOutSeconds`` (1.5 in ITGmania's
_fallback metrics). StepMania gives a sample no fade-in; ours fades in over ``FADE_IN_S`` so a loop's restart is
not a jump. The music goes through the game's one ``MusicPlayer`` (pygame's mixer stream) at the player's
volume; with no audio device the player is silent and so is the preview. Time is the screen's UI time, handed
in every frame, so a test (or the headless tour) runs it on its own clock.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Protocol

from game.messages import cut
from game.names import printable

if TYPE_CHECKING:
    from game.chart.song import Song

__all__ = ["FADE_IN_S", "FADE_OUT_S", "MusicPreview", "PREVIEW_DELAY_S", "envelope"]

PREVIEW_DELAY_S = 0.25  # StepMania's SampleMusicDelay
FADE_OUT_S = 1.5  # SampleMusicFadeOutSeconds (ITGmania's _fallback theme)
FADE_IN_S = 0.5  # ours (StepMania's sample starts at full volume)


class PreviewPlayer(Protocol):
    """What the preview needs of ``game.audio.music.MusicPlayer``."""

    @property
    def available(self) -> bool: ...

    @property
    def busy(self) -> bool: ...

    def load(self, path: str | os.PathLike[str]) -> None: ...

    def play(self, start_s: float = 0.0) -> None: ...

    def stop(self) -> None: ...

    def set_volume(self, volume: float) -> None: ...


def envelope(t: float, length: float, fade_in_s: float = FADE_IN_S, fade_out_s: float = FADE_OUT_S) -> float:
    """The preview's volume (0..1) ``t`` seconds into a sample of ``length`` seconds: up over the fade-in, down
    to silence over the last ``fade_out_s`` (each at most a quarter and a half of a short sample)."""
    fade_in = min(fade_in_s, length / 4)
    fade_out = min(fade_out_s, length / 2)
    up = 1.0 if fade_in <= 0 else t / fade_in
    down = 1.0 if fade_out <= 0 else (length - t) / fade_out
    return max(0.0, min(1.0, up, down))


class MusicPreview:
    """The preview of the song song select highlights: ``want(song, now)`` every frame, then ``update``."""

    def __init__(self, player: PreviewPlayer | None, delay_s: float = PREVIEW_DELAY_S, fade_in_s: float = FADE_IN_S,
                 fade_out_s: float = FADE_OUT_S) -> None:
        self.player = player
        self.delay_s, self.fade_in_s, self.fade_out_s = delay_s, fade_in_s, fade_out_s
        self.song: Song | None = None  # the song highlighted
        self.playing = False  # its sample is playing (it was started and not stopped)
        self.loops = 0  # times the sample started again
        self._asked_at = 0.0
        self._started_at = 0.0
        self._volume = 1.0  # the player's volume, given back when the preview stops
        self._failed: set[object] = set()  # music files that would not play: not tried again

    @property
    def audible(self) -> bool:
        """Whether a preview can be heard at all (a player with an audio device)."""
        return self.player is not None and self.player.available

    def want(self, song: Song | None, now: float) -> None:
        """``song`` is highlighted at UI time ``now``: a new one stops the last one's sample and starts its rest."""
        if song is not self.song:
            self._halt()
            self.song, self._asked_at = song, now

    def stop(self) -> None:
        """Stop the sample (play starts, another screen covers song select, it is left); the song is forgotten, so
        the next ``want`` rests again before playing."""
        self._halt()
        self.song = None

    def update(self, now: float, volume: float) -> str | None:
        """Start, fade and loop the sample at UI time ``now`` at the player's ``volume`` (0..1); a music file that
        cannot be played is one line, returned once."""
        self._volume = volume
        song = self.song
        if song is None or song.music_path is None or not self.audible or song.music_path in self._failed:
            return None
        if not self.playing:
            if now - self._asked_at < self.delay_s:
                return None
            return self._start(song, now, volume)
        elapsed = now - self._started_at
        if elapsed >= song.sample_length or not self.player.busy:  # the sample's end, or the music's
            self.loops += 1
            return self._start(song, now, volume)
        self.player.set_volume(volume * envelope(elapsed, song.sample_length, self.fade_in_s, self.fade_out_s))
        return None

    def position(self, now: float) -> float | None:
        """Seconds into the sample at ``now`` while it plays, else None."""
        return now - self._started_at if self.playing else None

    def _start(self, song: Song, now: float, volume: float) -> str | None:
        player = self.player
        try:
            player.set_volume(0.0 if self.fade_in_s > 0 else volume)
            if self.loops == 0:
                player.load(song.music_path)
            player.play(song.sample_start)
        except Exception as exc:  # noqa: BLE001 - any decoder or mixer error: no preview for this file, one line
            self._failed.add(song.music_path)
            player.set_volume(volume)
            self.playing = False
            return f"{printable(song.music_path)}: no music preview ({cut(printable(str(exc)), 120)})"
        self.playing = True
        self._started_at = now
        return None

    def _halt(self) -> None:
        if self.playing and self.player is not None:
            self.player.stop()
            self.player.set_volume(self._volume)
        self.playing = False
        self.loops = 0
