"""Temporary files of killed saves go as soon as their folder is next opened; a write in progress never does."""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from game.atomic import STALE_TEMP_S, atomic_open, clean_stale_temps
from game.commands.play import load_services
from game.scores import REPLAY_DIR, SCORES_FILE, ScoreBook
from game.services import UserDirs

ROOT = Path(__file__).resolve().parents[2]
# A writer that stops in the middle of an atomic save of argv[1] (its temporary file written, not renamed).
PAUSED_WRITER = """
import sys
from game.atomic import atomic_open
with atomic_open(sys.argv[1]) as f:
    f.write("half a file")
    f.flush()
    print("writing", flush=True)
    sys.stdin.read()
"""


def temps(folder: Path) -> list[Path]:
    return sorted(folder.glob(".*.tmp"))


def paused_writer(target: Path) -> subprocess.Popen:
    child = subprocess.Popen([sys.executable, "-c", PAUSED_WRITER, str(target)], cwd=ROOT,
                             env={**os.environ, "PYTHONPATH": str(ROOT)}, stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "writing"
    return child


def kill(child: subprocess.Popen) -> None:
    os.kill(child.pid, signal.SIGKILL)
    child.wait()  # reaped: its pid names no process now
    child.stdin.close()
    child.stdout.close()


def test_a_killed_writers_temps_go_when_the_folders_are_opened(tmp_path: Path) -> None:
    dirs = UserDirs(tmp_path / "config", tmp_path / "data")
    (dirs.data / REPLAY_DIR).mkdir(parents=True)
    dirs.config.mkdir()
    targets = [dirs.data / SCORES_FILE, dirs.data / REPLAY_DIR / "a.jsonl", dirs.settings_file]
    writers = [paused_writer(target) for target in targets]
    live = [temps(target.parent) for target in targets]
    assert all(len(found) == 1 and f".{os.getpid()}-" not in found[0].name for found in live)
    ScoreBook.load(dirs)  # a live writer's temporary files are its writes in progress: kept
    load_services(argparse.Namespace(songs_dir=[]), dirs)
    assert [temps(target.parent) for target in targets] == live
    for child in writers:
        kill(child)
    book = ScoreBook.load(dirs)  # the next opening removes what the killed writers left, at once
    assert temps(dirs.data) == temps(dirs.data / REPLAY_DIR) == [] and not book.warnings
    assert temps(dirs.config) == live[2]  # the settings folder is opened by load_services ...
    load_services(argparse.Namespace(songs_dir=[]), dirs)
    assert temps(dirs.config) == []  # ... which cleans it too
    assert not any(target.exists() for target in targets), "no half-written file took a target's place"


def test_a_write_in_progress_in_this_process_is_kept(tmp_path: Path) -> None:
    target = tmp_path / SCORES_FILE
    with atomic_open(target) as f:
        f.write("new")
        f.flush()
        (mine,) = temps(tmp_path)
        assert f".{os.getpid()}-" in mine.name
        assert clean_stale_temps(tmp_path) == 0 and temps(tmp_path) == [mine]
        ScoreBook.load(UserDirs(tmp_path / "config", tmp_path))
        assert temps(tmp_path) == [mine]
    assert target.read_text() == "new" and temps(tmp_path) == []


def test_old_names_and_other_files_wait_for_the_hour(tmp_path: Path) -> None:
    old_style = tmp_path / f".{SCORES_FILE}.abcd1234.tmp"  # no pid: named before pids were in the name
    not_ours = tmp_path / ".notes.tmp"  # not a name atomic_open gives
    for path in (old_style, not_ours):
        path.write_text("x")
    assert clean_stale_temps(tmp_path) == 0
    hour_ago = time.time() - STALE_TEMP_S - 60
    for path in (old_style, not_ours):
        os.utime(path, (hour_ago, hour_ago))
    assert clean_stale_temps(tmp_path) == 1 and temps(tmp_path) == [not_ours]


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="process start times come from /proc")
def test_a_temp_older_than_the_process_holding_its_pid_is_stale(tmp_path: Path) -> None:
    """A pid taken by a later process (containers start at the same pid each run) names no writer."""
    minute_ago = time.time() - 60
    child = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.read()"], stdin=subprocess.PIPE)
    try:
        reused = tmp_path / f".{SCORES_FILE}.{child.pid}-abcd1234.tmp"  # left before the child began
        current = tmp_path / f".settings.toml.{child.pid}-efgh5678.tmp"  # the child's own, being written
        reused.write_text("x")
        current.write_text("x")
        os.utime(reused, (minute_ago, minute_ago))
        assert clean_stale_temps(tmp_path) == 1 and temps(tmp_path) == [current]
    finally:
        child.stdin.close()
        child.wait()
