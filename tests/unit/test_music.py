"""Music playback and the audio song clock on SDL's dummy audio driver, with a real decoded OGG."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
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


def calm(trace: np.ndarray) -> bool:
    """Whether neither this process nor the audio thread was held up (judged without the clock)."""
    mono, _, raw = trace[~np.isnan(trace[:, 2])][3:].T  # (the first callback makes a one-buffer step)
    return bool(np.all(np.diff(mono) < 0.03) and np.all(np.abs(np.diff(raw) - np.diff(mono)) < 0.02))


def calm_run(scenario: Callable[[], list[np.ndarray]]) -> list[np.ndarray]:
    """Run a timing scenario until its traces are calm; skip if the machine stays too busy."""
    for _ in range(5):
        traces = scenario()
        if all(calm(t) for t in traces):
            return traces
    pytest.skip("machine too busy: the dummy audio device stalled in every attempt")


def test_clock_follows_the_music_at_real_time(player: MusicPlayer) -> None:
    assert player.raw_position_s() is None  # nothing played yet
    assert player.output_latency_s == pytest.approx(1024 / 44100)
    clock = AudioSongClock(player)

    def scenario() -> list[np.ndarray]:
        clock.start(0.0)
        return [sample(clock, 0.4)]

    (trace,) = calm_run(scenario)
    mono, now, raw = trace.T
    assert np.all(np.diff(now) >= 0)
    assert np.polyfit(mono, raw, 1)[0] == pytest.approx(1.0, abs=0.05)  # the device plays at real time
    steady = mono > mono[0] + 0.1
    assert np.polyfit(mono[steady], now[steady], 1)[0] == pytest.approx(1.0, abs=0.05)
    assert np.abs(now - (raw - player.output_latency_s))[steady].max() < 0.01  # it follows the audio
    assert player.busy


def test_play_from_an_offset(player: MusicPlayer) -> None:
    clock = AudioSongClock(player)

    def scenario() -> list[np.ndarray]:
        clock.start(1.5)
        return [sample(clock, 0.3)]

    (trace,) = calm_run(scenario)
    mono, now, raw = trace.T
    assert 1.5 <= raw[0] < 1.55 and raw[-1] == pytest.approx(1.5 + mono[-1] - mono[0], abs=0.03)
    assert now[-1] == pytest.approx(raw[-1] - player.output_latency_s, abs=0.01)


def test_pause_freezes_and_resume_runs_on(player: MusicPlayer) -> None:
    clock = AudioSongClock(player)
    frozen = raw_at_pause = 0.0

    def scenario() -> list[np.ndarray]:
        nonlocal frozen, raw_at_pause
        clock.start(0.0)
        before = sample(clock, 0.25)
        clock.pause()
        frozen, raw_at_pause = clock.now(), player.raw_position_s()
        time.sleep(0.2)
        assert clock.now() == frozen and player.raw_position_s() == raw_at_pause
        clock.resume()
        return [before, sample(clock, 0.3)]

    _, after = calm_run(scenario)
    mono, now, raw = after.T
    assert np.all(now >= frozen) and now[0] - frozen < 0.01  # no jump on resume
    assert raw[-1] == pytest.approx(raw_at_pause + mono[-1] - mono[0], abs=0.03)  # the music ran on
    assert now[-1] == pytest.approx(raw[-1] - player.output_latency_s, abs=0.015)  # and so did the clock


def test_lead_in_starts_the_music_at_zero(player: MusicPlayer) -> None:
    clock = AudioSongClock(player)

    def scenario() -> list[np.ndarray]:
        clock.start(-0.2)
        assert clock.now() < -0.15 and not player.busy
        return [sample(clock, 0.45)]

    (trace,) = calm_run(scenario)
    mono, now, raw = trace.T
    assert player.busy
    assert np.all(np.diff(now) >= 0)
    assert np.isnan(raw[0])
    assert now[-1] == pytest.approx(raw[-1] - player.output_latency_s, abs=0.01)
    # The music begins at the first mixer callback after play(), up to a buffer (and then some) late.
    assert -0.05 < now[-1] - (-0.2 + mono[-1] - mono[0]) < 0.01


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


class FakePlayer:
    """A stand-in MusicPlayer whose handed-out position the test sets."""

    available = True
    output_latency_s = 0.02

    def __init__(self) -> None:
        self.raw: float | None = None
        self.calls: list[str] = []

    def raw_position_s(self) -> float | None:
        return self.raw

    def play(self, start_s: float = 0.0) -> None:
        self.calls.append(f"play {start_s:g}")
        self.raw = start_s

    def pause(self) -> None:
        self.calls.append("pause")

    def resume(self) -> None:
        self.calls.append("resume")

    def stop(self) -> None:
        self.calls.append("stop")
        self.raw = None


def test_song_time_waits_for_the_first_buffer_and_ignores_the_unpause_reading() -> None:
    player, mono = FakePlayer(), [100.0]
    clock = AudioSongClock(player, monotonic=lambda: mono[0])  # type: ignore[arg-type]
    lat = clock.clock.latency_s
    clock.start(1.0)
    mono[0], player.raw = 100.004, 1.004  # get_pos ticks along before the first callback ...
    assert clock.now() == pytest.approx(1.0 - lat)  # ... but the music has not begun
    mono[0], player.raw = 100.006, 1.0 + 0.02 + 0.001  # first buffer handed over
    assert clock.now() == pytest.approx(1.021 - lat)
    for _ in range(60):
        mono[0] += 1 / 60
        player.raw += 1 / 60
        clock.now()
    clock.pause()
    frozen = clock.now()
    mono[0] += 5.0
    clock.resume()
    player.raw += 5.0  # the first reading after unpause counts the pause as playing time
    assert clock.now() == pytest.approx(frozen)
    player.raw -= 5.0
    for _ in range(30):
        mono[0] += 1 / 60
        player.raw += 1 / 60
        out = clock.now()
    assert out == pytest.approx(player.raw - lat, abs=1e-3)
    clock.stop()
    clock.resume()  # not after a stop
    assert clock.now() == out and player.calls == ["play 1", "pause", "resume", "stop"]



SILENT_OPEN = "from game.audio.music import MusicPlayer; p = MusicPlayer.open(); print(p.message or 'sound'); p.close()"


def test_a_missing_sound_card_is_one_line_of_ours(tmp_path: Path) -> None:
    """ALSA with no card prints ten lines of its own to stderr while the mixer starts; they stay off the console,
    and the player hears of it in our one line (on a machine with a card: sound, and nothing on stderr)."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "SDL_AUDIODRIVER": "alsa", "PYGAME_HIDE_SUPPORT_PROMPT": "1", "HOME": str(tmp_path)}
    result = subprocess.run([sys.executable, "-c", SILENT_OPEN], cwd=Path(__file__).resolve().parents[2], env=env,
                            capture_output=True, text=True, timeout=30)
    assert result.returncode == 0 and result.stderr == "", result.stderr
    assert result.stdout == "sound\n" or result.stdout.endswith("the game runs silent\n"), result.stdout
