"""Files the user owns are read only when they are regular files: a FIFO never blocks start-up, a device is
never read, and each reader says so in one line naming the file."""

from __future__ import annotations

import json
import os
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from game.userfile import FileTooLargeError, NotRegularFileError, read_user_bytes, read_user_text


def within(call: Callable[[], Any], limit_s: float = 10.0) -> Any:
    """``call()`` in a thread; fails (instead of hanging the suite) when it blocks; re-raises its error."""
    box: list[tuple[Any, BaseException | None]] = []

    def work() -> None:
        try:
            box.append((call(), None))
        except BaseException as exc:  # noqa: BLE001 - handed back to the test
            box.append((None, exc))

    threading.Thread(target=work, daemon=True).start()
    for _ in range(int(limit_s * 20)):
        if box:
            break
        threading.Event().wait(0.05)
    assert box, f"blocked for {limit_s} s"
    if box[0][1] is not None:
        raise box[0][1]
    return box[0][0]


@pytest.fixture
def fifo(tmp_path: Path) -> Path:
    path = tmp_path / "a-fifo"
    os.mkfifo(path)
    return path


def test_regular_files_are_read(tmp_path: Path) -> None:
    path = tmp_path / "f.txt"
    path.write_bytes("é\n".encode())
    assert read_user_bytes(path) == "é\n".encode() and read_user_text(path) == "é\n"
    with pytest.raises(FileTooLargeError, match="larger than 2 bytes"):
        read_user_bytes(path, max_bytes=2)
    with pytest.raises(FileNotFoundError):
        read_user_bytes(tmp_path / "gone")


@pytest.mark.parametrize("kind", ["fifo", "device", "folder"])
def test_anything_else_is_refused_at_once(tmp_path: Path, fifo: Path, kind: str) -> None:
    path = {"fifo": fifo, "device": Path("/dev/zero"), "folder": tmp_path}[kind]
    with pytest.raises(NotRegularFileError, match="not a regular file") as caught:
        within(lambda: read_user_bytes(path))
    assert isinstance(caught.value, OSError) and caught.value.filename == str(path)


def test_a_fifo_stage_file_is_a_broken_stage(tmp_path: Path) -> None:
    from game.stages import StageError, load_stage, scan_stages

    (tmp_path / "stages").mkdir()
    os.mkfifo(tmp_path / "stages" / "pipe.toml")
    with pytest.raises(StageError, match="not a regular file"):
        within(lambda: load_stage(tmp_path / "stages" / "pipe.toml"))
    _, broken = within(lambda: scan_stages([tmp_path / "stages"]))
    assert [b.path.name for b in broken] == ["pipe.toml"]


def test_a_fifo_replay_is_one_error(fifo: Path) -> None:
    from game.input.replay import ReplayError, load_replay

    with pytest.raises(ReplayError, match="not a regular file"):
        within(lambda: load_replay(fifo))


def test_a_fifo_scores_file_is_left_alone(tmp_path: Path) -> None:
    from game.scores import SCORES_FILE, ScoreBook
    from game.services import UserDirs

    dirs = UserDirs(tmp_path / "config", tmp_path / "data")
    dirs.data.mkdir()
    os.mkfifo(dirs.data / SCORES_FILE)
    book = within(lambda: ScoreBook.load(dirs))
    assert book.read_only and len(book.warnings) == 1 and "not a regular file" in book.warnings[0]


def test_a_fifo_calibration_is_one_error(fifo: Path) -> None:
    from game.input.tracker.rig_calibration import CalibrationError, StereoCalibration

    with pytest.raises(CalibrationError, match="not a regular file"):
        within(lambda: StereoCalibration.load(fifo))


def test_a_calibration_with_a_huge_number_is_one_error(tmp_path: Path) -> None:
    from game.input.tracker.rig_calibration import CalibrationError, StereoCalibration

    path = tmp_path / "cal.json"
    eye = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    data = {"k1": eye, "d1": [0], "k2": eye, "d2": [0], "r": eye, "t": [0, 0, 0], "size": [640, 480]}
    path.write_text(json.dumps(data).replace("[[1, 0, 0]", "[[" + "1" * 400 + ", 0, 0]", 1))
    with pytest.raises(CalibrationError) as caught:
        StereoCalibration.load(path)
    assert str(caught.value).startswith(f"{path}: ") and len(str(caught.value)) < 400
