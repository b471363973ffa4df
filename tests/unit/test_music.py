"""Music playback and the audio song clock on SDL's dummy audio driver, with a real decoded OGG."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import soundfile

from game.audio.music import AudioSongClock, MusicError, MusicPlayer

RATE = 44100


@pytest.fixture
def song_ogg(tmp_path: Path) -> Path:
    t = np.arange(int(4.0 * RATE)) / RATE
    tone = (0.2 * np.sin(2 * np.pi * 440 * t)).astype(np.float32)
    path = tmp_path / "song.ogg"
    soundfile.write(str(path), np.stack([tone, tone], axis=1), RATE, format="OGG", subtype="VORBIS")
    return path


@pytest.fixture
def player(monkeypatch: pytest.MonkeyPatch, song_ogg: Path) -> Iterator[MusicPlayer]:
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    p = MusicPlayer.open()
    assert p.available, p.message
    p.load(song_ogg)
    yield p
    p.close()


def sample(clock: AudioSongClock, seconds: float) -> np.ndarray:
    """(monotonic time, song time, raw audio position) read every few ms for ``seconds``."""
    out = []
    end = time.monotonic() + seconds
    while (m := time.monotonic()) < end:
        now = clock.now()
        raw = clock.player.raw_position_s()
        out.append((m, now, np.nan if raw is None else raw))
        time.sleep(0.004)
    return np.array(out)


def test_clock_follows_the_music_at_real_time(player: MusicPlayer) -> None:
    assert player.raw_position_s() is None  # nothing played yet
    assert player.output_latency_s == pytest.approx(1024 / 44100)
    clock = AudioSongClock(player)
    clock.start(0.0)
    trace = sample(clock, 0.6)
    mono, now, raw = trace.T
    assert np.all(np.diff(now) >= 0)
    late = mono > mono[0] + 0.2
    audio_rate = np.polyfit(mono[late], raw[late], 1)[0]
    clock_rate = np.polyfit(mono[late], now[late], 1)[0]
    import os, threading; print("PROBE", audio_rate, clock_rate, os.getloadavg(), threading.enumerate())
    assert audio_rate == pytest.approx(1.0, abs=0.1)  # the dummy device plays at about real time
    assert clock_rate == pytest.approx(audio_rate, abs=0.05)  # and the clock follows it
    assert now[-1] == pytest.approx(raw[-1] - player.output_latency_s, abs=0.03)
    assert now[-1] == pytest.approx(mono[-1] - mono[0] - player.output_latency_s, abs=0.06)
    assert player.busy


def test_play_from_an_offset(player: MusicPlayer) -> None:
    clock = AudioSongClock(player)
    clock.start(1.5)
    time.sleep(0.3)
    raw = player.raw_position_s()
    assert raw is not None and 1.5 < raw < 1.5 + 0.3 + 0.1  # get_pos itself starts from 0
    assert clock.now() == pytest.approx(1.8 - player.output_latency_s, abs=0.05)


def test_pause_freezes_and_resume_runs_on(player: MusicPlayer) -> None:
    clock = AudioSongClock(player)
    clock.start(0.0)
    sample(clock, 0.25)
    clock.pause()
    frozen = clock.now()
    time.sleep(0.2)
    assert clock.now() == frozen
    clock.resume()
    trace = sample(clock, 0.3)
    assert trace[0, 1] >= frozen and trace[-1, 1] == pytest.approx(frozen + 0.3, abs=0.05)


def test_lead_in_starts_the_music_at_zero(player: MusicPlayer) -> None:
    clock = AudioSongClock(player)
    clock.start(-0.2)
    assert clock.now() < -0.15 and not player.busy
    trace = sample(clock, 0.45)
    assert player.busy
    assert np.all(np.diff(trace[:, 1]) >= 0)
    assert trace[-1, 1] == pytest.approx(0.25, abs=0.05)


def test_bad_music_files_name_the_file(player: MusicPlayer, tmp_path: Path) -> None:
    with pytest.raises(MusicError, match="missing.ogg: cannot load music"):
        player.load(tmp_path / "missing.ogg")
    garbage = tmp_path / "garbage.ogg"
    garbage.write_bytes(b"not an ogg file" * 100)
    with pytest.raises(MusicError, match="garbage.ogg: cannot load music"):
        player.load(garbage)


def test_no_audio_device_runs_silent_on_the_monotonic_clock(monkeypatch: pytest.MonkeyPatch,
                                                             song_ogg: Path) -> None:
    monkeypatch.setenv("SDL_AUDIODRIVER", "no-such-driver")
    player = MusicPlayer.open()
    assert not player.available
    assert "no audio device" in player.message and "no-such-driver" in player.message
    player.load(song_ogg)
    mono = [10.0]
    clock = AudioSongClock(player, monotonic=lambda: mono[0], user_offset_ms=0.0)
    clock.start(-1.0)
    assert clock.now() == -1.0
    mono[0] = 10.5
    assert clock.now() == pytest.approx(-0.5)
    mono[0] = 11.25
    assert clock.now() == pytest.approx(0.25)  # the (silent) music has started
    clock.pause()
    mono[0] = 13.0
    assert clock.now() == pytest.approx(0.25)
    clock.resume()
    mono[0] = 14.0
    assert clock.now() == pytest.approx(1.25)
    assert player.raw_position_s() is None and player.output_latency_s == 0.0
    player.close()
