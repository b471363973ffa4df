"""Test helpers: write small StepMania simfiles and silent audio files into temporary folders."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from math import lcm
from pathlib import Path

import numpy as np
import soundfile

BeatLike = Fraction | int | str


@dataclass(frozen=True)
class ChartSpec:
    """One chart to write. ``timing`` holds .ssc chart tags (BPMS, STOPS, OFFSET, ...)."""

    notes: str
    difficulty: str = "Hard"
    meter: int = 5
    stepstype: str = "dance-single"
    description: str = ""
    timing: Mapping[str, str] = field(default_factory=dict)


def note_rows(notes: Iterable[tuple[BeatLike, int, str]], columns: int = 4, min_measures: int = 1) -> str:
    """Note data for ``(beat, column, char)`` notes; each measure gets the row count its beats need."""
    by_measure: dict[int, list[tuple[Fraction, int, str]]] = {}
    for beat, column, char in notes:
        b = Fraction(beat)
        by_measure.setdefault(int(b // 4), []).append((b - 4 * (b // 4), column, char))
    measures = []
    for m in range(max([min_measures - 1, *by_measure]) + 1):
        entries = by_measure.get(m, [])
        per_beat = lcm(1, *(b.denominator for b, _, _ in entries))
        rows = [["0"] * columns for _ in range(4 * per_beat)]
        for b, column, char in entries:
            rows[int(b * per_beat)][column] = char
        measures.append("\n".join("".join(r) for r in rows))
    return "\n,\n".join(measures)


def _tags(tags: Mapping[str, object]) -> str:
    return "".join(f"#{key}:{value};\n" for key, value in tags.items() if value is not None)


def sm_text(charts: Iterable[ChartSpec], **tags: object) -> str:
    """A .sm file: header tags (upper-case keyword arguments override the defaults) and charts."""
    header = {"TITLE": "Test Song", "ARTIST": "Test Artist", "MUSIC": "song.ogg", "OFFSET": "0.000",
              "BPMS": "0.000=120.000"}
    header.update(tags)
    parts = [_tags(header)]
    for c in charts:
        parts.append(f"#NOTES:\n     {c.stepstype}:\n     {c.description}:\n     {c.difficulty}:\n"
                     f"     {c.meter}:\n     0,0,0,0,0:\n{c.notes}\n;\n")
    return "".join(parts)


def ssc_text(charts: Iterable[ChartSpec], **tags: object) -> str:
    """A .ssc (v0.83) file; each chart's ``timing`` tags are written inside the chart."""
    header = {"VERSION": "0.83", "TITLE": "Test Song", "ARTIST": "Test Artist", "MUSIC": "song.ogg",
              "OFFSET": "0.000", "BPMS": "0.000=120.000"}
    header.update(tags)
    parts = [_tags(header)]
    for c in charts:
        parts.append("#NOTEDATA:;\n")
        parts.append(_tags({"STEPSTYPE": c.stepstype, "DESCRIPTION": c.description,
                            "DIFFICULTY": c.difficulty, "METER": c.meter, **c.timing}))
        parts.append(f"#NOTES:\n{c.notes}\n;\n")
    return "".join(parts)


def write_silence(path: Path, seconds: float = 0.5, samplerate: int = 8000) -> Path:
    """A mono file of silence; the format follows the suffix (.wav, .ogg, .flac)."""
    fmt = {".wav": "WAV", ".ogg": "OGG", ".flac": "FLAC"}[path.suffix.lower()]
    subtype = "VORBIS" if fmt == "OGG" else None
    soundfile.write(str(path), np.zeros(int(seconds * samplerate), dtype=np.float32), samplerate,
                    format=fmt, subtype=subtype)
    return path


def write_song(root: Path, name: str, text: str | bytes, *, suffix: str = ".sm",
               audio: str | None = "song.ogg", audio_seconds: float = 0.5, encoding: str = "utf-8") -> Path:
    """Make ``root/name/`` with the simfile (text or raw bytes) and silent audio; returns the folder."""
    folder = root / name
    folder.mkdir(parents=True, exist_ok=True)
    data = text if isinstance(text, bytes) else text.encode(encoding)
    (folder / f"{name}{suffix}").write_bytes(data)
    if audio is not None:
        write_silence(folder / audio, audio_seconds)
    return folder


def stream(count: int, start_beat: BeatLike = 0,
           step: BeatLike = Fraction(1, 2)) -> list[tuple[Fraction, int, str]]:
    """``count`` taps cycling over the panels, ``step`` beats apart."""
    b0, dt = Fraction(start_beat), Fraction(step)
    return [(b0 + i * dt, i % 4, "1") for i in range(count)]
