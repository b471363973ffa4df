"""Fuzz simfiles: every damaged .ssc/.sm loads as a Song or raises SongLoadError naming the file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from game.chart.loader import SongLoadError, load_song
from tests.fuzz.mutations import damaged
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, ssc_text, stream, write_silence

CASES = 1500  # per format: 3000 in all
NOTES = note_rows([*stream(12), (1, 0, "2"), (3, 0, "3"), (2, 1, "M"), (5, 2, "4"), (6, 2, "3"), (7, 3, "L")])
CHARTS = [ChartSpec(NOTES, "Hard", 8, description="fuzz"),
          ChartSpec(NOTES, "Easy", 3, timing={"BPMS": "0=150,4=75", "STOPS": "2=0.5", "OFFSET": "0.1"})]
BASES = {
    ".ssc": ssc_text(CHARTS, STOPS="1.5=0.25", DELAYS="3=0.1", WARPS="6=1", FAKES="7=0.5").encode(),
    ".sm": sm_text(CHARTS[:1], STOPS="1.5=0.25", DISPLAYBPM="120", SAMPLESTART="1.0").encode(),
}


@pytest.mark.parametrize("suffix", sorted(BASES))
def test_damaged_simfiles(tmp_path: Path, suffix: str) -> None:
    folder = tmp_path / "Song"
    folder.mkdir()
    write_silence(folder / "song.ogg", 0.2)
    path = folder / f"Song{suffix}"
    path.write_bytes(BASES[suffix])
    assert len(load_song(folder).charts) == (2 if suffix == ".ssc" else 1)  # the base case is valid

    @settings(max_examples=CASES, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(data=damaged(BASES[suffix]))
    def check(data: bytes) -> None:
        path.write_bytes(data)
        try:
            song = load_song(folder)
        except SongLoadError as exc:
            assert str(exc).startswith(f"{path}: "), exc
            return
        assert song.charts
        for chart in song.charts:
            notes = chart.notes
            assert len(notes) and np.isfinite(notes.time).all() and np.isfinite(notes.end_time).all()
            assert (np.diff(notes.time) >= 0).all()
            assert ((notes.panel >= 0) & (notes.panel < 4)).all()

    check()
