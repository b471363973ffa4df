"""Generated charts: they load, every difficulty is there, density rises, low levels never cross
over or double-step, and autoplay plays every chart to all W1."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import soundfile as sf

from game.audio.beat_testset import make_case
from game.chart.autochart import LEVELS
from game.chart.autochart_song import autochart_file
from game.chart.loader import load_song
from game.chart.notes import NoteKind
from game.chart.song import Song
from game.input.autoplay import AutoplaySource
from game.play.session import PlaySession
from game.play.windows import TimingWindows

LEFT, RIGHT = 0, 3


@pytest.fixture(scope="module")
def song(tmp_path_factory: pytest.TempPathFactory) -> Song:
    """A synthetic 174 BPM drum-and-bass clip (16ths in its snare) charted into a songs folder."""
    tmp = tmp_path_factory.mktemp("autochart")
    case = make_case("drums_174")
    wav = tmp / "Night Run.wav"
    sf.write(wav, case.audio.samples, case.audio.sr)
    ssc = autochart_file(wav, tmp / "Songs")
    return load_song(ssc.parent)


def test_song_folder_loads_with_every_difficulty(song: Song) -> None:
    assert song.warnings == ()
    assert song.music_path is not None and song.music_path.name == "Night Run.wav"
    assert [c.difficulty for c in song.charts] == [lv.name for lv in LEVELS]
    assert song.bpm_range == (174.0, 174.0)
    meters = [c.meter for c in song.charts]
    assert meters == sorted(meters) and meters[0] <= 2 and meters[-1] >= 9


def test_density_rises_level_by_level(song: Song) -> None:
    rows = [len(np.unique(c.notes.row)) for c in song.charts]
    assert all(a < b for a, b in zip(rows, rows[1:], strict=False)), rows


def test_steps_sit_on_the_grid_of_their_level(song: Song) -> None:
    steps = {"Beginner": 1.0, "Easy": 1.0, "Medium": 0.5, "Hard": 0.5, "Challenge": 0.25}
    for chart in song.charts:
        beats = chart.notes.beat
        assert np.allclose(beats / steps[chart.difficulty], np.round(beats / steps[chart.difficulty]))
    challenge = song.charts[-1].notes.beat
    assert np.any(np.isclose(challenge % 0.5, 0.25)), "the snare's 16ths should reach Challenge"


@pytest.mark.parametrize("difficulty", ["Beginner", "Easy"])
def test_low_levels_alternate_feet_without_crossovers(song: Song, difficulty: str) -> None:
    """Row n is stepped by the left foot when n is even: so left panel only on even rows, right on odd."""
    chart = next(c for c in song.charts if c.difficulty == difficulty)
    _, counts = np.unique(chart.notes.row, return_counts=True)
    assert np.all(counts == 1), "no jumps at low levels"
    panels = chart.notes.panel
    order = np.arange(panels.shape[0])
    assert not np.any((panels == LEFT) & (order % 2 == 1))
    assert not np.any((panels == RIGHT) & (order % 2 == 0))


def test_higher_levels_have_jumps_and_holds(song: Song) -> None:
    hard = next(c for c in song.charts if c.difficulty == "Hard")
    _, counts = np.unique(hard.notes.row, return_counts=True)
    assert np.any(counts == 2)
    assert np.any(np.concatenate([c.notes.kind for c in song.charts]) == NoteKind.HOLD)


def test_every_chart_plays_to_all_w1_on_autoplay(song: Song) -> None:
    for chart in song.charts:
        session = PlaySession(chart.notes, TimingWindows.stepmania())
        source = AutoplaySource(chart.notes)
        for now in np.arange(0.0, song.length_s + 1.0, 1 / 60):
            session.feed(source.poll(float(now)))
            session.advance(float(now))
        report = session.report(0)
        assert report["judgments"]["W1"] == chart.notes.judged_count(), chart.difficulty
        assert report["judgments"]["LetGo"] == 0 and report["grade"] == "AAAA"


def test_notes_land_on_the_music(song: Song, tmp_path: Path) -> None:
    """Every note of every chart is within 5 ms of a true beat subdivision of the clip."""
    truth = make_case("drums_174").beats
    sixteenths = np.interp(np.arange(0, truth.shape[0] - 0.75, 0.25), np.arange(truth.shape[0]), truth)
    for chart in song.charts:
        d = np.min(np.abs(chart.notes.time[:, None] - sixteenths[None, :]), axis=1)
        assert np.max(d) < 0.005, chart.difficulty


def test_five_distinct_meters_from_1_to_12(song: Song) -> None:
    meters = [c.meter for c in song.charts]
    assert len(set(meters)) == 5 and meters == sorted(meters) and meters[0] >= 1 and meters[-1] <= 12


def _longest_run(beats: np.ndarray, step: float) -> int:
    """Most rows in a row ``step`` beats apart."""
    rows = np.unique(beats)
    best = run = 1
    for gap in np.diff(rows):
        run = run + 1 if np.isclose(gap, step) else 1
        best = max(best, run)
    return best


def test_levels_differ_in_rhythm(song: Song) -> None:
    """Beginner steps at most every other beat, Medium's eighths come in figures of three at most, Hard streams
    them, only Challenge has sixteenths."""
    charts = {c.difficulty: c for c in song.charts}
    assert np.min(np.diff(np.unique(charts["Beginner"].notes.beat))) >= 2.0
    assert _longest_run(charts["Medium"].notes.beat, 0.5) <= 3
    assert _longest_run(charts["Hard"].notes.beat, 0.5) > 3
    for name, chart in charts.items():
        sixteenths = np.isclose(chart.notes.beat % 0.5, 0.25)
        assert np.any(sixteenths) == (name == "Challenge"), name


def test_ssc_opens_with_the_beat_confidence(song: Song) -> None:
    text = next(song.folder.glob("*.ssc")).read_text(encoding="utf-8")
    first = text.splitlines()[0]
    assert first.startswith("// Cam2Dance autochart: beat confidence ") and "BPM 174" in first


def test_title_and_artist_come_from_the_tags(tmp_path: Path) -> None:
    case = make_case("clicks_120")
    tagged, bare = tmp_path / "track01.flac", tmp_path / "My Song.wav"
    with sf.SoundFile(tagged, "w", case.audio.sr, 1, subtype="PCM_16") as f:
        f.title, f.artist = "Clockwork Heart", "The Metronomes"
        f.write(case.audio.samples)
    sf.write(bare, case.audio.samples, case.audio.sr)
    songs = [load_song(autochart_file(p, tmp_path / "Songs", ("Easy",)).parent) for p in (tagged, bare)]
    assert [(s.title, s.artist) for s in songs] == [("Clockwork Heart", "The Metronomes"), ("My Song", "")]
