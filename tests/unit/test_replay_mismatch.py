"""A replay recorded on another song, chart or simfile is named in one line and not played unless forced."""

from __future__ import annotations

import shutil
from pathlib import Path

from game.chart.library import scan_songs
from game.chart.loader import load_song
from game.input import AutoplaySource, ReplayHeader, ReplayRecorder, load_replay
from game.input.replay import mismatch
from game.scores import ScoreBook
from game.services import UserDirs
from tests.e2e.conftest import run_game
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, stream, write_song

ROOT = Path(__file__).resolve().parents[2]
FAST = ("--headless", "--size", "160x90", "--fps", "4", "--no-stage")


def two_chart_song(root: Path, name: str = "Song"):
    charts = [ChartSpec(note_rows(stream(8)), "Easy", 2), ChartSpec(note_rows(stream(12)), "Hard", 7)]
    return load_song(write_song(root, name, sm_text(charts)))


def test_mismatch_names_each_difference(tmp_path: Path) -> None:
    song = two_chart_song(tmp_path)
    easy, hard = song.charts
    header = ReplayHeader.for_chart(song, easy)
    assert mismatch(header, song, easy) is None
    assert "chart 'Easy' 2 (this is Hard 7)" in mismatch(header, song, hard)
    copy = load_song(shutil.copytree(song.folder, tmp_path / "Other"))
    assert "song 'Song' (this is 'Other')" in mismatch(header, copy, copy.charts[0])
    with song.simfile_path.open("a") as f:
        f.write("// edited\n")  # same notes, another file
    edited = load_song(song.folder)
    assert "SHA-1 differs" in mismatch(header, edited, edited.charts[0])
    song.simfile_path.unlink()
    assert "cannot be read" in mismatch(header, edited, edited.charts[0])


def test_demo_refuses_another_chart_unless_forced(tmp_path: Path) -> None:
    songs, _ = scan_songs([ROOT / "assets" / "songs"])
    song = next(s for s in songs if len(s.charts) > 1)
    recorded, other = song.charts[0], song.charts[-1]
    path = tmp_path / "r.jsonl"
    recorder = ReplayRecorder(ReplayHeader.for_chart(song, recorded))
    recorder.extend(AutoplaySource(recorded.notes).poll(1e9))
    recorder.save(path)
    home = tmp_path / "home"
    common = ("demo", "--song", song.name, "--replay", str(path), *FAST)
    refused = run_game(*common, "--difficulty", other.difficulty, tmp_home=home, timeout=120)
    assert refused.returncode == 2, refused.stdout + refused.stderr
    lines = refused.stderr.strip().splitlines()  # a refusal is an error line: stderr, as every command's
    assert len(lines) == 1 and lines[0].startswith(f"demo: {path}: recorded on chart '{recorded.difficulty}'"), lines
    assert "not played" in lines[0] and "--force" in lines[0]
    forced = run_game(*common, "--difficulty", other.difficulty, "--force", tmp_home=home, timeout=300)
    assert forced.returncode == 0, forced.stdout + forced.stderr
    assert "playing it anyway" in forced.stdout
    # without --song and --difficulty the replay's own song and chart are played: no refusal, a perfect score
    named = run_game("demo", "--replay", str(path), *FAST, tmp_home=home, timeout=300)
    assert named.returncode == 0 and "recorded on" not in named.stdout, named.stdout + named.stderr
    assert f"[{recorded.difficulty} {recorded.meter}]: 100.00%" in named.stdout, named.stdout


class _App:
    """What ``watch_replay`` uses before it plays: the score book and the message line."""

    def __init__(self, scores: ScoreBook) -> None:
        self.scores, self.lines = scores, []

    def notify(self, message: str) -> None:
        self.lines.append(message)


def test_watching_a_kept_replay_of_an_edited_simfile_is_refused(tmp_path: Path) -> None:
    from game.screens.replays import watch_replay

    song = two_chart_song(tmp_path / "songs")
    chart = song.charts[0]
    book = ScoreBook.load(UserDirs(tmp_path / "config", tmp_path / "data"))
    report = {"grade": "A", "score_percent": 90.0, "max_combo": 8, "judgments": {"W1": 8}}
    book.add(song, chart, report, AutoplaySource(chart.notes).poll(1e9))
    with song.simfile_path.open("a") as f:
        f.write("// edited\n")
    edited = load_song(song.folder)
    (entry,) = book.top(edited, edited.charts[0])  # same notes: the same table
    app = _App(book)
    assert watch_replay(app, edited, edited.charts[0], entry, None, []) is False
    assert len(app.lines) == 1 and "SHA-1 differs" in app.lines[0] and "not played" in app.lines[0]
    assert load_replay(book.replay_path(entry)).events  # the replay itself is kept
