"""The sync calibration song: a click track at 120 BPM, 30 s, made with the synthesizer.

Run ``python -m game.content.sync_song [OUT_DIR]`` to regenerate ``assets/calibration/``; the output is the
same bytes on every run (a fixed Ogg serial, as for the bundled songs). Every click is a snare with a hi-hat on
top: a sharp attack to tap to, gone before the next beat (a kick would still ring); the bar's first is louder.
"""

from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np

from game.atomic import write_bytes_atomic
from game.audio.synth import Tone, render
from game.content.songs import encode_ogg
from game.paths import SYNC_SONG_DIR
from game.play.sync_offset import BeatTrack

__all__ = ["CALIBRATION_FILE", "CALIBRATION_TRACK", "DEFAULT_OUT_DIR", "click_track", "write_calibration"]

CALIBRATION_TRACK = BeatTrack(bpm=120.0, first_s=1.0, length_s=30.0)
DEFAULT_OUT_DIR = SYNC_SONG_DIR
CALIBRATION_FILE = DEFAULT_OUT_DIR / "click_120bpm.ogg"
SEED = zlib.crc32(b"cam2dance calibration")


def click_track(track: BeatTrack = CALIBRATION_TRACK) -> np.ndarray:
    """The track's mono float32 samples: a click on every beat, accented on the bar."""
    tones = []
    for i, t in enumerate(track.beats()):
        velocity = 1.0 if i % 4 == 0 else 0.65
        tones += [Tone("snare", float(t), velocity=velocity), Tone("hat", float(t), velocity=velocity)]
    return render(tones, track.length_s, SEED)


def write_calibration(out_dir: Path = DEFAULT_OUT_DIR) -> list[Path]:
    """Write the calibration song into ``out_dir`` (atomically); returns the paths written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / CALIBRATION_FILE.name
    write_bytes_atomic(path, encode_ogg(click_track(), serial=SEED))
    return [path]


def main(argv: list[str] | None = None) -> int:
    """Command line: build the calibration song into the given folder (default: the assets folder)."""
    from game.cli_args import folder_argument

    for path in write_calibration(folder_argument("python -m game.content.sync_song", DEFAULT_OUT_DIR, argv)):
        print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
