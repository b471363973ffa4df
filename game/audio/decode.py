"""Decode a music file for analysis: mono float32 samples at the file's own rate, with clear errors.

soundfile (libsndfile) is the decoder family playback uses, so sample zero here is sample zero there.
Every problem raises :class:`AudioError` with one line ``"<file>: <problem>"``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import soundfile as sf

__all__ = ["MAX_SECONDS", "MIN_SECONDS", "SILENCE_DB", "Audio", "AudioError", "AudioTags", "load_audio", "read_tags"]

MIN_SECONDS = 4.0  # a chart needs a few bars; shorter clips are refused
MAX_SECONDS = 20 * 60.0  # longer files are not songs (a DJ set, an audio book): refused before decoding
SILENCE_DB = -60.0  # a file whose peak is below this (dBFS) is silent
_BLOCK = 1 << 18  # frames decoded per read, mixed to mono as they come (bounded memory)
MAX_TAG_CHARS = 200
_CONTROL = re.compile(r"[\x00-\x1f\x7f]+")


class AudioError(Exception):
    """An audio file cannot be analysed; the message is ``"<file>: <problem>"``."""


@dataclass(frozen=True)
class Audio:
    """Mono samples (float32, -1..1) at ``sr`` Hz."""

    samples: np.ndarray
    sr: int
    path: Path | None = None

    @property
    def duration(self) -> float:
        return self.samples.shape[0] / self.sr


@dataclass(frozen=True)
class AudioTags:
    """The title and artist a music file names itself by ("" when it has none)."""

    title: str = ""
    artist: str = ""


def _tag(text: object) -> str:
    from game.names import printable

    return _CONTROL.sub(" ", printable(text or "")).strip()[:MAX_TAG_CHARS]


def read_tags(path: Path) -> AudioTags:
    """The file's title and artist tags (ID3, Vorbis comments, RIFF INFO: what libsndfile reads); empty ones
    when it has none or cannot be read."""
    try:
        with sf.SoundFile(str(path)) as f:
            return AudioTags(_tag(f.title), _tag(f.artist))
    except (RuntimeError, OSError, ValueError, TypeError):
        return AudioTags()


def load_audio(path: Path) -> Audio:
    """Decode ``path`` to mono; refuse what is not audio, too short, too long or silent."""
    path = Path(path)
    try:
        info = sf.info(str(path))
    except (RuntimeError, OSError, ValueError, TypeError) as exc:  # sf.LibsndfileError is a RuntimeError
        reason = "file not found" if not path.exists() else f"not an audio file soundfile can decode ({_short(exc)})"
        raise AudioError(f"{path}: {reason}") from None
    duration = info.frames / info.samplerate if info.samplerate else 0.0
    if duration > MAX_SECONDS:
        raise AudioError(f"{path}: {duration / 60:.1f} minutes long; songs up to {MAX_SECONDS / 60:.0f} minutes "
                         "can be charted")
    if duration < MIN_SECONDS:
        raise AudioError(f"{path}: only {duration:.1f} s of audio; a chart needs at least {MIN_SECONDS:.0f} s")
    try:
        mono = _decode_mono(path, info.channels)
    except (RuntimeError, OSError, ValueError) as exc:
        raise AudioError(f"{path}: cannot decode audio ({_short(exc)})") from None
    audio = Audio(mono, int(info.samplerate), path)
    peak = float(np.max(np.abs(mono))) if mono.size else 0.0
    if peak <= 10 ** (SILENCE_DB / 20):
        raise AudioError(f"{path}: the audio is silent (peak {_db(peak)}); nothing to chart")
    return audio


def _decode_mono(path: Path, channels: int) -> np.ndarray:
    parts = []
    with sf.SoundFile(str(path)) as f:
        for block in f.blocks(blocksize=_BLOCK, dtype="float32", always_2d=True):
            parts.append(block.mean(axis=1, dtype=np.float32) if channels > 1 else block[:, 0].copy())
    return np.concatenate(parts) if parts else np.zeros(0, np.float32)


def _db(peak: float) -> str:
    return "-inf dBFS" if peak <= 0 else f"{20 * np.log10(peak):.0f} dBFS"


def _short(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__
