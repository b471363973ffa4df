"""Autochart on real recorded songs with human charts (Debian's fretsonfire-songs-sectoid), when present.

The set lives in the user cache; ``python run_game.py bench --section autochart --out DIR`` fetches it. Every
song must be charted (never refused) at the human tempo (octave and BPM within 0.05), without a BPM change,
on the human beats (the beat, not the off-beat), with its confidence in the .ssc, every chart playing to 100 %
on autoplay. The human grid is placed on the audio by the song's measured lag (``realsongs.grid_lag``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from game.bench import realsongs
from game.bench.autochart import beat_errors_ms, score_autoplay

SONGS = realsongs.cache_dir() / realsongs.SONGS_PATH
pytestmark = pytest.mark.skipif(not SONGS.is_dir(), reason=f"the real set ({realsongs.PACKAGE}) is not in {SONGS}; "
                                "`python run_game.py bench --section autochart --out DIR` fetches it")


@pytest.fixture(scope="module")
def charted(tmp_path_factory: pytest.TempPathFactory) -> list[tuple]:
    from game.audio.decode import load_audio
    from game.chart.autochart_song import chart_file
    from game.chart.loader import load_song

    out = []
    for real in realsongs.read_real_set(SONGS):
        audio = load_audio(real.audio)
        truth = real.beats + realsongs.grid_lag(audio.samples, audio.sr, real.beats)
        result = chart_file(real.audio, tmp_path_factory.mktemp("real") / real.name)
        out.append((real, truth, result, load_song(result.ssc.parent)))
    return out


def test_the_whole_set_is_there(charted: list[tuple]) -> None:
    assert len(charted) == 4


def test_every_song_at_the_human_tempo_without_a_change(charted: list[tuple]) -> None:
    for real, _, result, song in charted:
        assert len(real.tempo) == 1, real.name  # the set's songs keep one tempo
        assert result.grid.bpms == ((0.0, result.grid.bpms[0][1]),), real.name
        assert abs(result.grid.bpms[0][1] - real.tempo[0][1]) <= 0.05, real.name
        assert song.warnings == () and len(song.charts) == 5


def test_beats_sit_on_the_human_beats(charted: list[tuple]) -> None:
    """On the beat, not the off-beat: the median human beat within 10 ms of a chart beat."""
    for real, truth, result, _ in charted:
        assert np.median(beat_errors_ms(truth, result.grid)) <= 10.0, real.name


def test_confidence_is_written(charted: list[tuple]) -> None:
    for real, _, result, _ in charted:
        first = Path(result.ssc).read_text(encoding="utf-8").splitlines()[0]
        assert first.startswith("// Cam2Dance autochart: beat confidence"), real.name
        assert 0.0 < result.grid.confidence <= 1.0


def test_every_chart_plays_to_100_percent_on_autoplay(charted: list[tuple]) -> None:
    for real, _, _, song in charted:
        for chart in song.charts:
            assert score_autoplay(chart) == 100.0, (real.name, chart.difficulty)
