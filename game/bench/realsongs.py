"""Real music with a human tempo map: Debian's ``fretsonfire-songs-sectoid`` (MIT), fetched when absent.

Four songs composed and performed by Sectoid, each a recorded ``song.ogg`` and a human-made MIDI chart
(``notes.mid``) whose tempo map is the truth. The package is fetched with ``apt-get download`` and unpacked
with ``dpkg -x`` into the user cache (never into the repository); :func:`fetch_real_set` says in one line why
when it cannot.

The MIDI grid's time 0 is not the audio's sample 0 in these files: each song's attacks come 22-39 ms after
its human beats (the guitar stem's notes lag the same way), an alignment Frets on Fire players calibrate
away. :func:`grid_lag` measures it on the human grid alone (the median attack of the stronger half of the
beats, from 30 ms before to 80 ms after each), with no autochart output involved.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["PACKAGE", "RealSong", "cache_dir", "fetch_real_set", "grid_lag", "read_real_set", "read_tempo_map"]

PACKAGE = "fretsonfire-songs-sectoid"
SONGS_PATH = Path("usr/share/games/fretsonfire/data/songs/sectoid")
FETCH_TIMEOUT_S = 300
LAG_WINDOW_S = (0.03, 0.08)  # where a human beat's attack is looked for: this long before and after it


@dataclass(frozen=True)
class RealSong:
    """One song of the real set: its audio file and the human beat times (seconds, MIDI clock)."""

    name: str
    audio: Path
    beats: np.ndarray  # every beat of the tempo map from the first to the last charted note
    tempo: tuple[tuple[float, float], ...]  # (beat, bpm) as the MIDI file changes it


def cache_dir() -> Path:
    """Where the real set is unpacked: the user cache."""
    import platformdirs

    return Path(platformdirs.user_cache_dir("cam2dance")) / "realsongs" / PACKAGE


def fetch_real_set(cache: Path | None = None) -> tuple[Path | None, str]:
    """The real set's songs folder, fetched and unpacked when absent; ``(None, why)`` when it cannot be had."""
    cache = cache or cache_dir()
    songs = cache / SONGS_PATH
    if songs.is_dir():
        return songs, ""
    if shutil.which("apt-get") is None or shutil.which("dpkg") is None:
        return None, f"{PACKAGE}: apt-get and dpkg are needed to fetch it (a Debian or Ubuntu machine)"
    with tempfile.TemporaryDirectory(prefix="cam2dance-realset-") as tmp:
        try:
            subprocess.run(["apt-get", "download", PACKAGE], cwd=tmp, check=True, capture_output=True, text=True,
                           timeout=FETCH_TIMEOUT_S)
            deb = next(Path(tmp).glob("*.deb"))
            cache.mkdir(parents=True, exist_ok=True)
            subprocess.run(["dpkg", "-x", str(deb), str(cache)], check=True, capture_output=True, text=True,
                           timeout=FETCH_TIMEOUT_S)
        except subprocess.CalledProcessError as exc:
            lines = (exc.stderr or exc.stdout or "").strip().splitlines()
            return None, f"{PACKAGE}: {exc.cmd[0]} failed: {lines[-1] if lines else f'exit {exc.returncode}'}"
        except (OSError, subprocess.SubprocessError, StopIteration) as exc:
            return None, f"{PACKAGE}: cannot fetch it ({type(exc).__name__}: {exc})"
    return (songs, "") if songs.is_dir() else (None, f"{PACKAGE}: unpacked, but {SONGS_PATH} is not in it")


def read_tempo_map(midi: Path) -> tuple[np.ndarray, tuple[tuple[float, float], ...], tuple[float, float]]:
    """A MIDI file's beat times (seconds) up to its last event, its ``(beat, bpm)`` changes, and the first and
    last note-on times."""
    import mido

    mid = mido.MidiFile(str(midi))
    tempos: dict[int, int] = {}
    notes: list[int] = []
    end = 0
    for track in mid.tracks:
        tick = 0
        for msg in track:
            tick += msg.time
            if msg.type == "set_tempo":
                tempos[tick] = msg.tempo  # the last one at a tick wins
            elif msg.type == "note_on" and msg.velocity > 0:
                notes.append(tick)
        end = max(end, tick)
    changes = sorted(tempos.items()) or [(0, 500000)]
    if changes[0][0] > 0:
        changes.insert(0, (0, 500000))  # MIDI's default tempo until the first change
    tpb = mid.ticks_per_beat
    ticks = np.arange(0, end + tpb, tpb, dtype=np.float64)

    def seconds(at: np.ndarray) -> np.ndarray:
        out = np.zeros(at.shape[0])
        for j, (start, tempo) in enumerate(changes):
            stop = changes[j + 1][0] if j + 1 < len(changes) else np.inf
            out += np.clip(at - start, 0, stop - start) / tpb * tempo / 1e6
        return out

    bpms: list[tuple[float, float]] = []
    for start, tempo in changes:
        bpm = round(mido.tempo2bpm(tempo), 4)
        if not bpms or abs(bpms[-1][1] - bpm) > 1e-3:
            bpms.append((start / tpb, bpm))
    span = seconds(np.array([min(notes), max(notes)], dtype=np.float64)) if notes else np.array([0.0, 0.0])
    return seconds(ticks), tuple(bpms), (float(span[0]), float(span[1]))


def read_real_set(songs: Path) -> list[RealSong]:
    """Every song folder with a ``song.ogg`` and a ``notes.mid``, by name."""
    out = []
    for folder in sorted(p for p in songs.iterdir() if p.is_dir()):
        audio, midi = folder / "song.ogg", folder / "notes.mid"
        if not (audio.is_file() and midi.is_file()):
            continue
        beats, tempo, (first, last) = read_tempo_map(midi)
        out.append(RealSong(folder.name, audio, beats[(beats >= first - 1e-6) & (beats <= last + 1e-6)], tempo))
    return out


def grid_lag(samples: np.ndarray, sr: int, beats: np.ndarray) -> float:
    """Seconds from the human beats to the music's attacks: the median over the stronger half of the beats."""
    from game.audio.onsets import attack_times

    beats = beats[(beats > LAG_WINDOW_S[0]) & (beats < samples.shape[0] / sr - LAG_WINDOW_S[1])]
    if beats.size == 0:
        return 0.0
    found = attack_times(samples, sr, beats, before=LAG_WINDOW_S[0], after=LAG_WINDOW_S[1])
    strong = found.strength >= np.median(found.strength)
    return float(np.median((found.times - beats)[strong]))
