"""Fuzz replay files: every damaged file loads or raises ReplayError naming the file."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, example, given, settings

from game.input.events import PanelEvent
from game.input.replay import Replay, ReplayError, ReplayHeader, ReplayRecorder, load_replay
from tests.fuzz.mutations import damaged

CASES = 3000


def _valid_replay(tmp: Path) -> bytes:
    recorder = ReplayRecorder(ReplayHeader("Song", "Hard", 9, "0" * 40, "2024-05-01T12:00:00+00:00", {"speed": 2.0}))
    recorder.extend(PanelEvent(i % 2, i % 4, i % 3 == 0, 0.25 * i) for i in range(12))
    recorder.save(tmp / "valid.jsonl")
    return (tmp / "valid.jsonl").read_bytes()


def test_damaged_replays(tmp_path: Path) -> None:
    path = tmp_path / "fuzzed.jsonl"

    @settings(max_examples=CASES, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(data=damaged(_valid_replay(tmp_path)))
    @example(data=b"[" * 100000 + b"\n")  # found by the fuzzer: RecursionError escaped json.loads
    def check(data: bytes) -> None:
        path.write_bytes(data)
        try:
            replay = load_replay(path)
        except ReplayError as exc:
            assert str(exc).startswith(f"{path}: "), exc
            return
        assert isinstance(replay, Replay)
        times = [e.t for e in replay.events]
        assert times == sorted(times)

    check()
