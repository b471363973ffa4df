"""Builds the bundled songs: synthesized OGG audio and an .ssc simfile with four generated charts.

Run ``python -m game.content.songs [OUT_DIR]`` to regenerate ``assets/songs/Cam2Dance``.
The output is byte-for-byte deterministic: libsndfile gives each Ogg stream a random serial
number (the only thing that differs between two encodes), so the pages are rewritten with a
serial derived from the song's seed and their checksums recomputed.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
import soundfile as sf
from simfile.ssc import SSCSimfile
from simfile.timing import BeatValue, BeatValues

from game.atomic import write_bytes_atomic, write_text_atomic
from game.audio.compose import SONGS, Composition, SongSpec, compose, render_composition
from game.audio.synth import SAMPLE_RATE
from game.chart.ssc_writer import PREVIEW_S, add_charts, ssc_beat
from game.chart.stepgen import StepChart, generate_all
from game.paths import GENERATED_SONGS

__all__ = ["ARTIST", "DEFAULT_OUT_DIR", "STAGES", "build_song", "build_songs", "encode_ogg", "make_simfile"]

ARTIST = "Cam2Dance Synth"
# The stage each bundled song asks for (#CAM2DANCESTAGE); a machine too slow for it falls back to "simple".
STAGES = {"GearShift": "stonehenge", "NeonArcade": "showcase", "NightCircuit": "campus"}
DEFAULT_OUT_DIR = GENERATED_SONGS
OGG_COMPRESSION = 0.6  # libsndfile's scale: Vorbis quality 0.4 (~80 kbit/s mono), under 1 MB a song
OGG_CHUNK = 1 << 15  # frames per write: one huge write overflows libvorbis's stack (it allocas per call)

Progress = Callable[[str], None]


def _crc_table() -> tuple[int, ...]:
    """Byte table of the Ogg page checksum: CRC-32, polynomial 0x04C11DB7, MSB first, init and xor 0."""
    table = []
    for byte in range(256):
        crc = byte << 24
        for _ in range(8):
            crc = ((crc << 1) ^ 0x04C11DB7) if crc & 0x80000000 else crc << 1
        table.append(crc & 0xFFFFFFFF)
    return tuple(table)


_CRC_TABLE = _crc_table()


def _ogg_crc(page: bytes) -> int:
    crc = 0
    for byte in page:
        crc = ((crc << 8) & 0xFFFFFFFF) ^ _CRC_TABLE[(crc >> 24) ^ byte]
    return crc


def _set_ogg_serial(data: bytes, serial: int) -> bytes:
    """Rewrite every page of a single-stream Ogg file to stream ``serial`` and fix its checksum."""
    out = bytearray(data)
    pos = 0
    while pos < len(out):
        if out[pos:pos + 4] != b"OggS":
            raise ValueError(f"not an Ogg page at byte {pos}")
        segments = out[pos + 26]
        size = 27 + segments + sum(out[pos + 27: pos + 27 + segments])
        out[pos + 14: pos + 18] = serial.to_bytes(4, "little")
        out[pos + 22: pos + 26] = bytes(4)  # the checksum is computed with its own field zeroed
        out[pos + 22: pos + 26] = _ogg_crc(bytes(out[pos: pos + size])).to_bytes(4, "little")
        pos += size
    return bytes(out)


def encode_ogg(audio: np.ndarray, serial: int, sr: int = SAMPLE_RATE) -> bytes:
    """Encode mono float audio as Ogg Vorbis (q0.4) with a fixed stream serial: same input, same bytes."""
    buf = io.BytesIO()
    with sf.SoundFile(buf, "w", sr, 1, format="OGG", subtype="VORBIS",
                      compression_level=OGG_COMPRESSION) as f:
        for i in range(0, audio.shape[0], OGG_CHUNK):
            f.write(audio[i: i + OGG_CHUNK])
    return _set_ogg_serial(buf.getvalue(), serial & 0xFFFFFFFF)


def _ms(value: Fraction | float) -> str:
    """Three decimals, as .ssc timing is written (the tempo map is exact to the millisecond)."""
    return f"{float(value):.3f}"


def _bpm_text(bpm: Fraction) -> str:
    return str(bpm.numerator) if bpm.denominator == 1 else _ms(bpm)


def make_simfile(composition: Composition, charts: tuple[StepChart, ...], music: str) -> SSCSimfile:
    """The song's .ssc: metadata, timing (song-wide, shared by all charts) and the charts."""
    spec = composition.spec
    tempo = spec.tempo
    sm = SSCSimfile.blank()
    sm.title = spec.title
    sm.artist = ARTIST
    sm.genre = spec.genre
    sm.credit = "Cam2Dance stepgen"
    sm.music = music
    sm.offset = _ms(-tempo.lead_in)
    sm.bpms = str(BeatValues(BeatValue(ssc_beat(b), Decimal(_ms(v))) for b, v in tempo.bpms))
    sm.stops = str(BeatValues(BeatValue(ssc_beat(b), Decimal(_ms(v))) for b, v in tempo.stops))
    low, high = min(v for _, v in tempo.bpms), max(v for _, v in tempo.bpms)
    sm.displaybpm = _bpm_text(low) if low == high else f"{_bpm_text(low)}:{_bpm_text(high)}"
    preview_beat = next(b for name, b in composition.section_starts if name == spec.preview)  # the first one
    sm.samplestart = _ms(tempo.time_at(preview_beat))
    sm.samplelength = _ms(PREVIEW_S)
    sm.musiclength = _ms(composition.length_s)
    sm["CAM2DANCESTAGE"] = STAGES[spec.folder]
    add_charts(sm, charts, "Cam2Dance stepgen", "generated")
    return sm


def build_song(spec: SongSpec, out_dir: Path, progress: Progress | None = None) -> Path:
    """Write ``out_dir/<folder>/<folder>.ssc`` and ``.ogg`` for one song; returns the .ssc path."""
    folder = Path(out_dir) / spec.folder
    folder.mkdir(parents=True, exist_ok=True)
    if progress:
        progress(f"{spec.title}: composing and rendering")
    composition = compose(spec)
    audio = render_composition(composition)
    if progress:
        progress(f"{spec.title}: encoding {composition.length_s:.1f} s of audio")
    ogg = folder / f"{spec.folder}.ogg"
    write_bytes_atomic(ogg, encode_ogg(audio, serial=spec.seed))
    if progress:
        progress(f"{spec.title}: writing charts")
    ssc = folder / f"{spec.folder}.ssc"
    write_text_atomic(ssc, str(make_simfile(composition, generate_all(composition), ogg.name)))
    return ssc


def build_songs(out_dir: Path, progress: Progress | None = None) -> list[Path]:
    """Build every bundled song into ``out_dir``; returns their .ssc paths. Same bytes every run."""
    return [build_song(spec, out_dir, progress) for spec in SONGS]


def main(argv: list[str] | None = None) -> int:
    """Command line: build the bundled songs into the given folder (default: the assets folder)."""
    from game.cli_args import folder_argument

    out_dir = folder_argument("python -m game.content.songs", DEFAULT_OUT_DIR, argv)
    for path in build_songs(out_dir, progress=print):
        print(f"wrote {path} ({path.with_suffix('.ogg').stat().st_size / 1e6:.2f} MB audio)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
