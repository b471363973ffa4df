"""The autochart bench section's parts: the MIDI tempo map as truth, fetching the real set (or saying why not),
beat errors against a chart's timing, and the report's tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from game.audio.beats import BeatGrid
from game.bench import realsongs
from game.bench.autochart import beat_errors_ms
from game.bench.report import markdown


def _midi(path: Path) -> Path:
    import mido

    mid = mido.MidiFile(ticks_per_beat=96)
    tempo, notes = mido.MidiTrack(), mido.MidiTrack()
    tempo.append(mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(120), time=0))
    tempo.append(mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(150), time=96 * 8))
    notes.append(mido.Message("note_on", note=60, velocity=90, time=96 * 2))
    notes.append(mido.Message("note_off", note=60, velocity=0, time=96 * 14))
    notes.append(mido.Message("note_on", note=62, velocity=90, time=0))
    notes.append(mido.Message("note_off", note=62, velocity=0, time=96))
    mid.tracks += [tempo, notes]
    mid.save(str(path))
    return path


def test_tempo_map_gives_the_human_beats(tmp_path: Path) -> None:
    beats, bpms, (first, last) = realsongs.read_tempo_map(_midi(tmp_path / "notes.mid"))
    assert bpms == ((0.0, 120.0), (8.0, 150.0))
    assert np.allclose(beats[:9], 0.5 * np.arange(9)) and np.allclose(np.diff(beats[8:]), 0.4)
    assert (first, last) == pytest.approx((1.0, 4.0 + 8 * 0.4))


def test_real_set_is_read_from_its_folders(tmp_path: Path) -> None:
    song = tmp_path / "A song"
    song.mkdir()
    _midi(song / "notes.mid")
    (song / "song.ogg").write_bytes(b"")
    (tmp_path / "no chart").mkdir()
    (real,) = realsongs.read_real_set(tmp_path)
    assert real.name == "A song" and real.beats[0] == pytest.approx(1.0) and real.beats[-1] == pytest.approx(7.2)


def test_fetch_says_why_without_apt(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(realsongs.shutil, "which", lambda name: None)
    songs, why = realsongs.fetch_real_set(tmp_path)
    assert songs is None and "\n" not in why and "apt-get" in why and realsongs.PACKAGE in why


def test_fetch_uses_what_is_there(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / realsongs.SONGS_PATH).mkdir(parents=True)
    monkeypatch.setattr(realsongs.subprocess, "run", lambda *a, **k: pytest.fail("fetched again"))
    assert realsongs.fetch_real_set(tmp_path) == (tmp_path / realsongs.SONGS_PATH, "")


def test_beat_errors_against_the_chart_timing() -> None:
    grid = BeatGrid(-0.5, ((0.0, 120.0), (8.0, 150.0)), ((4.0, 0.25),), np.zeros(0), np.zeros(0), np.zeros(0), 0.0)
    truth = grid.time_of(np.arange(0.0, 20.0)) + 0.003
    assert np.allclose(beat_errors_ms(truth, grid), 3.0)
    assert np.allclose(beat_errors_ms(truth + 0.25, grid)[:4], 247.0)  # half a beat off at 120 BPM


def test_report_has_the_song_and_chart_tables() -> None:
    meta = {"date": "now", "renderer": {"renderer": "r", "vendor": "v", "version": "1"}, "python": "3",
            "machine": "m", "notes": []}
    record = {"song": "Feelings", "set": "real", "true_bpm": 95.0, "bpm": 95.0, "bpm_error": 0.0, "octave_ok": True,
              "median_beat_ms": 5.3, "p95_beat_ms": 5.4, "bpm_changes": 0, "confidence": 0.18, "seconds": 2.0,
              "charts": [{"difficulty": "Easy", "meter": 3, "rows": 265, "nps": 1.03, "jumps": 0, "holds": 25,
                          "eighths": 0, "sixteenths": 0}]}
    text = markdown({"meta": meta, "autochart": [record]})
    assert "## Autochart" in text and "| Feelings | real | 95.00 | 95.00 | 0.00 | True | 5.30 |" in text
    assert "| Feelings | Easy | 3 | 265 | 1.03 |" in text
