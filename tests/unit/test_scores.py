"""The score book: ranking, top N, replays kept beside the table, edited charts, corrupt files set aside."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from game.chart.loader import load_song
from game.input import AutoplaySource, PanelEvent, load_replay
from game.scores import SCORES_FILE, ScoreBook, chart_key
from game.services import UserDirs
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, stream, write_song

ROOT = Path(__file__).resolve().parents[2]


def make_song(root: Path, taps: int = 8, name: str = "Song"):
    folder = write_song(root / "Pack", name, sm_text([ChartSpec(note_rows(stream(taps)), "Hard", 7)]))
    return load_song(folder)


def report(percent: float, grade: str = "A") -> dict:
    return {"grade": grade, "score_percent": percent, "max_combo": 8, "failed": False,
            "judgments": {"W1": 6, "W2": 2, "Miss": 0}}


def events(song) -> list[PanelEvent]:
    return AutoplaySource(song.charts[0].notes).poll(1e9)


@pytest.fixture
def dirs(tmp_path: Path) -> UserDirs:
    return UserDirs(tmp_path / "config", tmp_path / "data")


def test_ranks_top_n_and_reload(dirs: UserDirs, tmp_path: Path) -> None:
    song = make_song(tmp_path / "songs")
    chart = song.charts[0]
    book = ScoreBook.load(dirs)
    assert book.top(song, chart) == [] and not book.warnings
    book.top_n = 3
    assert book.add(song, chart, report(80.0), events(song)) == 1
    assert book.add(song, chart, report(90.0), events(song)) == 1
    assert book.add(song, chart, report(80.0), events(song)) == 3  # a tie ranks below the older score
    first_80 = book.top(song, chart)[1]
    assert book.add(song, chart, report(50.0), events(song)) is None
    assert book.add(song, chart, report(85.0), events(song)) == 2
    table = book.top(song, chart)
    assert [e.percent for e in table] == [90.0, 85.0, 80.0]
    assert table[2] == first_80
    # replays of the entries in the table exist; the one pushed out was removed
    replays = sorted(p.name for p in (dirs.data / "replays").iterdir())
    assert replays == sorted(e.replay for e in table)
    reloaded = ScoreBook.load(dirs, top_n=3)
    assert reloaded.top(song, chart) == table and not reloaded.warnings


def test_replay_of_a_best_score_plays_back(dirs: UserDirs, tmp_path: Path) -> None:
    song = make_song(tmp_path / "songs")
    chart = song.charts[0]
    book = ScoreBook.load(dirs)
    recorded = events(song)
    book.add(song, chart, report(100.0, "AAAA"), recorded)
    entry = book.top(song, chart)[0]
    replay = load_replay(book.replay_path(entry))
    assert list(replay.events) == recorded
    assert (replay.header.difficulty, replay.header.meter) == ("Hard", 7)
    assert entry.grade == "AAAA" and entry.judgments == {"W1": 6, "W2": 2, "Miss": 0}


def test_an_edited_chart_starts_a_new_table(dirs: UserDirs, tmp_path: Path) -> None:
    song = make_song(tmp_path / "songs", taps=8)
    book = ScoreBook.load(dirs)
    book.add(song, song.charts[0], report(99.0), events(song))
    edited = make_song(tmp_path / "songs", taps=9)  # same folder, same difficulty, one more note
    assert chart_key(song, song.charts[0]) != chart_key(edited, edited.charts[0])
    assert book.top(edited, edited.charts[0]) == []
    assert len(book.top(song, song.charts[0])) == 1


@pytest.mark.parametrize("text", [
    '{"format": "cam2dance-scores", "version": 1, "charts": {"k": [{"grade": "A"',  # truncated
    "not json at all",
    '{"format": "cam2dance-scores", "version": 1, "charts": {"k": [{"grade": "A", "percent": NaN, '
    '"judgments": {}, "max_combo": 0, "date": "2024-01-01T00:00:00", "replay": "a.jsonl"}]}}',
    '{"format": "cam2dance-scores", "version": 1, "charts": {"k": [{"grade": "A", "percent": 1, '
    '"judgments": {}, "max_combo": 0, "date": "2024-01-01T00:00:00", "replay": "../../etc/passwd"}]}}',
    '{"format": "other", "version": 1, "charts": {}}',
])
def test_corrupt_file_is_set_aside(dirs: UserDirs, tmp_path: Path, text: str) -> None:
    dirs.data.mkdir(parents=True)
    (dirs.data / SCORES_FILE).write_text(text)
    book = ScoreBook.load(dirs)
    assert book.tables == {}
    assert len(book.warnings) == 1 and str(dirs.data / SCORES_FILE) in book.warnings[0]
    aside = list(dirs.data.glob(f"{SCORES_FILE}.corrupt-*"))
    assert len(aside) == 1 and aside[0].read_text() == text
    assert aside[0].name in book.warnings[0]
    song = make_song(tmp_path / "songs")
    assert book.add(song, song.charts[0], report(70.0), events(song)) == 1
    assert ScoreBook.load(dirs).top(song, song.charts[0])[0].percent == 70.0


def test_unwritable_data_folder_keeps_the_score_in_memory(tmp_path: Path) -> None:
    """The data folder cannot be made (a file stands in its way; chmod would not stop root)."""
    (tmp_path / "blocked").write_text("a file, not a folder")
    dirs = UserDirs(tmp_path / "config", tmp_path / "blocked" / "data")
    song = make_song(tmp_path / "songs")
    book = ScoreBook.load(dirs)
    assert book.add(song, song.charts[0], report(70.0), events(song)) == 1
    assert len(book.warnings) == 1 and "cannot save the score" in book.warnings[0]
    assert book.top(song, song.charts[0])[0].percent == 70.0


def test_saved_file_is_plain_json(dirs: UserDirs, tmp_path: Path) -> None:
    song = make_song(tmp_path / "songs")
    book = ScoreBook.load(dirs)
    book.add(song, song.charts[0], report(70.0), events(song))
    document = json.loads((dirs.data / SCORES_FILE).read_text())
    assert document["format"] == "cam2dance-scores"
    assert list(document["charts"]) == [chart_key(song, song.charts[0])]
    assert chart_key(song, song.charts[0]).startswith("Pack/Song|Hard||")


def test_scores_module_is_gl_free() -> None:
    code = "import sys, game.scores; print(any(m.split('.')[0] in ('pygame', 'OpenGL') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_replay_is_watchable_with_demo(dirs: UserDirs, tmp_path: Path) -> None:
    """A best score's replay, saved by the book, plays back with ``demo --replay`` to the same score."""
    from game.chart.library import scan_songs
    from tests.e2e.conftest import run_game

    songs, _ = scan_songs([ROOT / "assets" / "songs"])
    song = songs[0]
    chart = song.charts[0]
    book = ScoreBook.load(dirs)
    book.add(song, chart, report(100.0, "AAAA"), AutoplaySource(chart.notes).poll(1e9))
    path = book.replay_path(book.top(song, chart)[0])
    result = run_game("demo", "--headless", "--song", song.name, "--difficulty", chart.difficulty,
                      "--replay", str(path), "--size", "160x90", "--fps", "4", tmp_home=tmp_path / "home",
                      timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "100.00%" in result.stdout
