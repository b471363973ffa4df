"""Song select's music preview on a recording player: it waits for the highlight to rest, starts at the sample
start, fades in and out, loops after the sample's length, stops when the highlight moves or play starts, gives
the volume back, and is silent (never an error) without an audio device."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import pytest

from game.audio.music import MusicPlayer
from game.audio.preview import FADE_IN_S, FADE_OUT_S, PREVIEW_DELAY_S, MusicPreview, envelope

VOLUME = 0.8
DT = 1 / 60


@dataclass
class FakeSong:
    """What the preview reads of a Song."""

    music_path: Path | None
    sample_start: float = 40.0
    sample_length: float = 12.0


@dataclass
class RecordingPlayer:
    """MusicPlayer's calls, recorded with the UI time they came at (``t`` set by the test)."""

    available: bool = True
    busy: bool = False
    t: float = 0.0
    calls: list[tuple[float, str, object]] = field(default_factory=list)
    volume: float = 1.0
    fail_load: bool = False

    def load(self, path: object) -> None:
        if self.fail_load:
            raise RuntimeError("unknown format")
        self.calls.append((self.t, "load", path))

    def play(self, start_s: float = 0.0) -> None:
        self.busy = True
        self.calls.append((self.t, "play", start_s))

    def stop(self) -> None:
        self.busy = False
        self.calls.append((self.t, "stop", None))

    def set_volume(self, volume: float) -> None:
        self.volume = volume

    def named(self, name: str) -> list[tuple[float, object]]:
        return [(round(t, 4), arg) for t, what, arg in self.calls if what == name]


def run(preview: MusicPreview, player: RecordingPlayer, song: object, start: float, end: float) -> list[float]:
    """Frames from ``start`` to ``end`` with ``song`` highlighted; the volume after each."""
    volumes = []
    frames = round((end - start) / DT)
    for i in range(frames + 1):
        player.t = start + i * DT
        preview.want(song, player.t)
        preview.update(player.t, VOLUME)
        volumes.append(player.volume)
    return volumes


def test_the_sample_starts_once_the_highlight_rests_at_its_start() -> None:
    player, song = RecordingPlayer(), FakeSong(Path("a.ogg"), sample_start=40.0)
    preview = MusicPreview(player)
    run(preview, player, song, 0.0, PREVIEW_DELAY_S - DT)
    assert player.calls == [], "nothing before the delay (StepMania's SampleMusicDelay)"
    run(preview, player, song, PREVIEW_DELAY_S, PREVIEW_DELAY_S + 1.0)
    assert player.named("load") == [(PREVIEW_DELAY_S, Path("a.ogg"))]
    assert player.named("play") == [(PREVIEW_DELAY_S, 40.0)]


def test_it_fades_in_plays_at_the_set_volume_and_fades_out_before_the_end() -> None:
    player, song = RecordingPlayer(), FakeSong(Path("a.ogg"), sample_length=12.0)
    preview = MusicPreview(player, delay_s=0.0)
    volumes = run(preview, player, song, 0.0, 12.0 - DT)
    at = {round(i * DT, 4): v for i, v in enumerate(volumes)}
    assert at[0.0] == 0.0
    assert at[round(FADE_IN_S / 2, 4)] == pytest.approx(VOLUME / 2, abs=0.03)
    assert at[6.0] == pytest.approx(VOLUME)
    assert at[round(12.0 - FADE_OUT_S / 2, 4)] == pytest.approx(VOLUME / 2, abs=0.03)
    assert volumes[-1] < 0.02, "silent at the sample's end"
    assert all(b <= a + 1e-9 for a, b in zip(volumes[-80:], volumes[-79:], strict=False)), "the fade-out only falls"


def test_it_loops_after_the_sample_length_without_loading_again() -> None:
    player, song = RecordingPlayer(), FakeSong(Path("a.ogg"), sample_start=30.0, sample_length=10.0)
    preview = MusicPreview(player, delay_s=0.25)
    run(preview, player, song, 0.0, 25.0)
    starts = [t for t, _ in player.named("play")]
    assert [arg for _, arg in player.named("play")] == [30.0] * 3
    assert starts == pytest.approx([0.25, 10.25, 20.25], abs=DT)
    assert len(player.named("load")) == 1 and preview.loops == 2


def test_music_that_ends_before_the_sample_does_starts_again() -> None:
    player, song = RecordingPlayer(), FakeSong(Path("a.ogg"), sample_length=12.0)
    preview = MusicPreview(player, delay_s=0.0)
    run(preview, player, song, 0.0, 1.0)
    player.busy = False  # the file ended at 1 s into the sample
    run(preview, player, song, 1.0 + DT, 1.5)
    assert len(player.named("play")) == 2


def test_moving_stops_the_sample_gives_the_volume_back_and_the_next_song_rests_first() -> None:
    player = RecordingPlayer()
    first, second = FakeSong(Path("a.ogg")), FakeSong(Path("b.ogg"), sample_start=12.0)
    preview = MusicPreview(player)
    run(preview, player, first, 0.0, 1.0)
    player.t = 1.0 + DT
    preview.want(second, player.t)
    assert player.named("stop") == [(round(1.0 + DT, 4), None)] and player.volume == 1.0 * VOLUME
    run(preview, player, second, 1.0 + DT, 1.0 + DT + PREVIEW_DELAY_S - 2 * DT)
    assert [arg for _, arg in player.named("play")] == [40.0], "the new song waits for the highlight to rest"
    run(preview, player, second, 1.0 + DT + PREVIEW_DELAY_S, 2.0)
    assert [arg for _, arg in player.named("play")] == [40.0, 12.0]


def test_scrolling_past_songs_plays_none_of_them() -> None:
    player = RecordingPlayer()
    preview = MusicPreview(player)
    songs = [FakeSong(Path(f"{i}.ogg")) for i in range(30)]
    for i, song in enumerate(songs):  # one song every 0.1 s, faster than the delay
        run(preview, player, song, i * 0.1, i * 0.1 + 0.1 - DT)
    assert player.calls == []


def test_stop_when_play_starts_and_a_later_return_rests_again() -> None:
    player, song = RecordingPlayer(), FakeSong(Path("a.ogg"))
    preview = MusicPreview(player)
    run(preview, player, song, 0.0, 2.0)
    preview.stop()
    assert player.calls[-1][1] == "stop" and player.volume == VOLUME and not preview.playing
    preview.stop()  # twice: nothing more
    assert len(player.named("stop")) == 1
    run(preview, player, song, 60.0, 60.0 + PREVIEW_DELAY_S - DT)  # back from the play: the same song rests
    assert len(player.named("play")) == 1
    run(preview, player, song, 60.0 + PREVIEW_DELAY_S, 61.0)
    assert len(player.named("play")) == 2 and len(player.named("load")) == 2


def test_no_audio_device_no_music_file_and_a_file_that_will_not_play() -> None:
    silent = MusicPlayer(None, 44100, 1024, "no audio device")
    preview = MusicPreview(silent)
    for i in range(60):
        preview.want(FakeSong(Path("a.ogg")), i * 0.1)
        assert preview.update(i * 0.1, VOLUME) is None
    preview.stop()
    assert not preview.audible and not preview.playing
    none = MusicPreview(None)
    none.want(FakeSong(Path("a.ogg")), 0.0)
    assert none.update(5.0, VOLUME) is None
    player = RecordingPlayer()
    preview = MusicPreview(player, delay_s=0.0)
    preview.want(FakeSong(None), 0.0)
    assert preview.update(1.0, VOLUME) is None and player.calls == []
    player.fail_load = True
    song = FakeSong(Path("bad.ogg"))
    preview.want(song, 2.0)
    lines = [preview.update(2.0 + i * DT, VOLUME) for i in range(30)]
    said = [line for line in lines if line is not None]
    assert len(said) == 1 and said[0].startswith("bad.ogg: no music preview") and "unknown format" in said[0]
    assert player.volume == VOLUME and not preview.playing


def test_the_envelope_of_a_short_sample_keeps_its_fades_inside_it() -> None:
    assert envelope(0.0, 2.0) == 0.0 and envelope(2.0, 2.0) == 0.0
    assert envelope(1.0, 2.0) == pytest.approx(1.0)  # fade-in a quarter, fade-out a half of the sample
    assert envelope(-1.0, 12.0) == 0.0 and envelope(13.0, 12.0) == 0.0
    assert envelope(5.0, 12.0, fade_in_s=0.0, fade_out_s=0.0) == 1.0
