"""The autochart command: a song per file with a progress bar; bad input gives one line, never a traceback."""

from __future__ import annotations

import argparse
import io
from pathlib import Path

import numpy as np
import pytest
import soundfile as sf

from game.audio.beat_testset import make_case
from game.chart.library import scan_songs
from game.commands.autochart import add_autochart_parser, cmd_autochart


def _parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_autochart_parser(parser.add_subparsers(dest="command"))
    return parser.parse_args(["autochart", *argv])


def _run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = cmd_autochart(_parse(*argv), out, err)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def clip(tmp_path_factory: pytest.TempPathFactory) -> Path:
    case = make_case("clicks_120")
    path = tmp_path_factory.mktemp("clip") / "clicks.flac"
    sf.write(path, case.audio.samples, case.audio.sr)
    return path


def test_charts_a_file_into_a_listed_song(clip: Path, tmp_path: Path) -> None:
    code, out, err = _run(str(clip), "--out", str(tmp_path), "--difficulties", "easy", "Hard")
    assert code == 0 and err == ""
    assert "[1/1] clicks.flac" in out and "#" * 24 in out and "wrote" in out
    songs, broken = scan_songs([tmp_path])
    assert broken == [] and [s.title for s in songs] == ["clicks"]
    assert [c.difficulty for c in songs[0].charts] == ["Easy", "Hard"]


def test_unknown_difficulty_is_exit_2(clip: Path, tmp_path: Path) -> None:
    code, _, err = _run(str(clip), "--out", str(tmp_path), "--difficulties", "Expert")
    assert code == 2 and "unknown difficulty 'Expert'" in err


def _silence(path: Path, seconds: float, sr: int = 8000) -> Path:
    with sf.SoundFile(path, "w", sr, 1, subtype="PCM_16") as f:
        block = np.zeros(sr * 60, dtype=np.int16)
        for _ in range(int(seconds // 60)):
            f.write(block)
        f.write(np.zeros(int(sr * (seconds % 60)), dtype=np.int16))
    return path


def test_bad_inputs_give_one_line_each_naming_the_file(clip: Path, tmp_path: Path) -> None:
    not_audio = tmp_path / "notes.ogg"
    not_audio.write_text("this is not audio\n")
    short = tmp_path / "short.wav"
    sf.write(short, make_case("clicks_120").audio.samples[:44100], 44100)
    silent = _silence(tmp_path / "silence.flac", 600)
    hour = _silence(tmp_path / "hour.flac", 3600)
    missing = tmp_path / "missing.mp3"
    noise = tmp_path / "noise.wav"
    sf.write(noise, 0.3 * np.random.default_rng(1).standard_normal(22050 * 12), 22050)
    code, _, err = _run(str(not_audio), str(short), str(silent), str(hour), str(missing), str(noise), str(clip),
                        "--out", str(tmp_path / "Songs"))
    assert code == 1
    lines = err.splitlines()
    assert len(lines) == 6 and all(line.startswith("autochart: ") for line in lines)
    assert "Traceback" not in err
    expected = [(not_audio, "not an audio file"), (short, "only 1.0 s of audio"), (silent, "silent"),
                (hour, "60.0 minutes long"), (missing, "file not found"), (noise, "no steady beat found")]
    for line, (path, words) in zip(lines, expected, strict=True):
        assert str(path) in line and words in line, line
    songs, _ = scan_songs([tmp_path / "Songs"])
    assert [s.title for s in songs] == ["clicks"]  # the good file is charted all the same
