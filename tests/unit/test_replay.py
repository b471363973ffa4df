"""Replay files: exact round trips, the replay and recording sources, corrupt files, atomic writes."""

from __future__ import annotations

import hashlib
import json
import os
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from game.atomic import atomic_open, write_text_atomic
from game.chart.notes import NoteKind, NoteTrack
from game.chart.song import Chart, Song
from game.input import (
    AutoplaySource,
    PanelEvent,
    RecordingSource,
    ReplayError,
    ReplayHeader,
    ReplayRecorder,
    ReplaySource,
    load_replay,
)
from game.input.replay import file_sha1

HEADER = ReplayHeader("Test Song", "Hard", 9, "0" * 40, "2024-05-01T12:00:00+00:00", {"speed": 2.0})

events_strategy = st.lists(
    st.builds(PanelEvent, st.integers(0, 1), st.integers(0, 3), st.booleans(),
              st.floats(-10, 1e4, allow_nan=False, allow_infinity=False)),
    max_size=30,
)


def header_line(**changes: object) -> str:
    obj = HEADER.to_json()
    obj.update(changes)
    return json.dumps({k: v for k, v in obj.items() if v is not None})


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "bad.replay"
    path.write_text(text, encoding="utf-8")
    return path


@settings(max_examples=50, deadline=None)
@given(events=events_strategy)
def test_round_trip_is_exact(tmp_path_factory: pytest.TempPathFactory, events: list[PanelEvent]) -> None:
    path = tmp_path_factory.mktemp("r") / "play.replay"
    rec = ReplayRecorder(HEADER)
    rec.extend(events)
    rec.save(path)
    replay = load_replay(path)
    assert replay.header == HEADER
    assert replay.events == tuple(sorted(events, key=lambda e: e.t))
    assert replay == rec.replay()


def test_file_layout(tmp_path: Path) -> None:
    rec = ReplayRecorder(HEADER)
    rec.record(PanelEvent(0, 1, True, 12.3456789))
    rec.record(PanelEvent(1, 3, False, 0.1 + 0.2))
    rec.save(tmp_path / "a.replay")
    lines = (tmp_path / "a.replay").read_text(encoding="utf-8").split("\n")
    assert json.loads(lines[0])["format"] == "cam2dance-replay" and json.loads(lines[0])["version"] == 1
    assert lines[1:] == ['{"p":1,"panel":3,"down":false,"t":0.30000000000000004}',
                         '{"p":0,"panel":1,"down":true,"t":12.3456789}', ""]


def test_recorder_rejects_unloadable_events() -> None:
    rec = ReplayRecorder(HEADER)
    for bad in (PanelEvent(0, 4, True, 1.0), PanelEvent(2, 0, True, 1.0), PanelEvent(0, 0, True, np.nan)):
        with pytest.raises(ValueError, match="cannot record"):
            rec.record(bad)


def test_header_for_chart_hashes_the_simfile(tmp_path: Path) -> None:
    simfile = tmp_path / "song.sm"
    simfile.write_bytes(b"#TITLE:x;\n")
    song = Song("x", "y", tmp_path, simfile, None, (120.0, 120.0), 10.0, 0.0, 10.0, None)
    chart = Chart("Easy", 3, "", NoteTrack.empty(), None)
    header = ReplayHeader.for_chart(song, chart, {"offset_ms": 5})
    assert header.song == tmp_path.name and (header.difficulty, header.meter) == ("Easy", 3)
    assert header.simfile_sha1 == file_sha1(simfile) == hashlib.sha1(b"#TITLE:x;\n").hexdigest()
    datetime.fromisoformat(header.created)
    assert header.settings == {"offset_ms": 5}


def test_replay_source_and_recording_source(tmp_path: Path) -> None:
    notes = NoteTrack(np.array([1.0, 1.5]), np.array([2.0, 3.0]), np.array([1.0, 2.5]), np.array([2.0, 5.0]),
                      np.array([0, 2], np.int8), np.array([NoteKind.TAP, NoteKind.HOLD], np.int8),
                      np.array([0, 1], np.int32))
    rec = ReplayRecorder(HEADER)
    live = RecordingSource(AutoplaySource(notes), rec)
    seen = []
    for frame in range(200):
        seen += live.poll(frame / 60)
    assert seen == AutoplaySource(notes).events == rec.events
    rec.save(tmp_path / "p.replay")
    src = ReplaySource(load_replay(tmp_path / "p.replay").events)
    assert src.poll(0.99) == []
    assert src.poll(1.0) == [PanelEvent(0, 0, True, 1.0)]
    assert src.poll(1.0) == []
    assert src.poll(10.0) == seen[1:]


@pytest.mark.parametrize(("text", "line", "problem"), [
    ("", 1, "empty file"),
    ("{not json\n", 1, "bad JSON"),
    ('{"format": "something-else", "version": 1}\n', 1, "not a cam2dance-replay file"),
    (header_line(version=2) + "\n", 1, "unsupported replay version 2"),
    (header_line(song=None) + "\n", 1, "missing field 'song'"),
    (header_line(chart={"difficulty": "Hard"}) + "\n", 1, "missing field 'chart.meter'"),
    (header_line(chart={"difficulty": "Hard", "meter": True}) + "\n", 1, "'chart.meter' must not be a bool"),
    (header_line(created="yesterday") + "\n", 1, "not an ISO date"),
    (header_line(settings=[]) + "\n", 1, "'settings' has the wrong type"),
    (header_line() + '\n{"p":0,"panel":4,"down":true,"t":1.0}\n', 2, "bad panel 4"),
    (header_line() + '\n{"p":2,"panel":0,"down":true,"t":1.0}\n', 2, "bad player 2"),
    (header_line() + '\n{"p":0,"panel":0,"t":1.0}\n', 2, "missing field 'down'"),
    (header_line() + '\n{"p":0,"panel":0,"down":1,"t":1.0}\n', 2, "'down' has the wrong type"),
    (header_line() + '\n{"p":0,"panel":0,"down":true,"t":NaN}\n', 2, "NaN is not a finite number"),
    (header_line() + '\n{"p":0,"panel":0,"down":true,"t":1e999}\n', 2, "non-finite t"),
    (header_line() + '\n[1, 2]\n', 2, "expected an event object"),
    (header_line() + '\n{"p":0,"panel":0,"down":true,"t":2.0}\n{"p":0,"panel":0,"down":false,"t":1.5}\n', 3,
     "time goes backwards"),
    (header_line() + '\n{"p":0,"panel":0,"down":true,"t":2.0}\n{"p":0,"pan', 3, "truncated last line"),
])
def test_corrupt_files_name_file_line_and_problem(tmp_path: Path, text: str, line: int, problem: str) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ReplayError) as info:
        load_replay(path)
    message = str(info.value)
    assert message.startswith(f"{path}: line {line}: "), message
    assert problem in message, message


def test_unreadable_and_non_utf8_files(tmp_path: Path) -> None:
    with pytest.raises(ReplayError, match="cannot read replay"):
        load_replay(tmp_path / "missing.replay")
    path = tmp_path / "latin.replay"
    path.write_bytes(header_line().encode() + b"\n\xff\xfe\n")
    with pytest.raises(ReplayError, match="line 2: not UTF-8 text"):
        load_replay(path)


def test_last_line_without_newline_is_fine_when_complete(tmp_path: Path) -> None:
    path = write(tmp_path, header_line() + '\n\n{"p":0,"panel":0,"down":true,"t":2.0}')
    assert load_replay(path).events == (PanelEvent(0, 0, True, 2.0),)


def test_atomic_write_replaces_whole_file_or_nothing(tmp_path: Path) -> None:
    target = tmp_path / "config.toml"
    write_text_atomic(target, "old = 1\n")
    with pytest.raises(RuntimeError), atomic_open(target) as f:
        f.write("new = ")
        raise RuntimeError("crash mid-write")
    assert target.read_text() == "old = 1\n"
    assert os.listdir(tmp_path) == ["config.toml"]  # the temporary file is gone
    write_text_atomic(target, "new = 2\n")
    assert target.read_text() == "new = 2\n"
    with pytest.raises(ValueError, match="mode"):
        atomic_open(target, "a").__enter__()


@pytest.mark.skipif(os.name != "posix", reason="POSIX file modes")
def test_atomic_write_gives_the_mode_a_plain_open_would(tmp_path: Path) -> None:
    mask = os.umask(0o022)
    try:
        write_text_atomic(tmp_path / "scores.toml", "x = 1\n")
    finally:
        os.umask(mask)
    assert (tmp_path / "scores.toml").stat().st_mode & 0o777 == 0o644
