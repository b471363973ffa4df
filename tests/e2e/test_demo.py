"""The whole game, headless: title screen, autoplay of every bundled chart, replays across frame rates."""

from __future__ import annotations

import json
import os
import random
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from game.chart.library import scan_songs
from game.input.autoplay import AutoplaySource
from game.input.events import PanelEvent
from game.input.replay import ReplayHeader, ReplayRecorder
from tests.e2e.conftest import ROOT, read_report

BUNDLED = ROOT / "assets" / "songs"
# Judging does not depend on the stage (tests/e2e/test_stages.py covers it): these runs leave it out to stay quick.
FAST = ("--size", "320x180", "--no-stage")


def bundled_charts() -> list[tuple[str, str]]:
    songs, _ = scan_songs([BUNDLED])
    return [(song.name, chart.difficulty) for song in songs for chart in song.charts]


def assert_perfect(report: dict) -> None:
    j = report["judgments"]
    assert report["preset"] == "stepmania", report
    assert j["W1"] == report["chart"]["notes"], report
    assert report["row_judgments"]["W1"] <= j["W1"] and report["row_judgments"]["Miss"] == 0, report
    assert report["dance_points"]["actual"] == report["dance_points"]["possible"], report
    assert j["W2"] == j["W3"] == j["W4"] == j["W5"] == j["Miss"] == 0, report
    assert j["LetGo"] == 0 and j["HitMine"] == 0, report
    assert report["timing_error_ms"]["max_abs"] <= 1.0
    assert report["grade"] == "AAAA" and not report["failed"]


def test_play_reaches_title_screen(game) -> None:
    result = game("solo", "--headless", "--max-frames", "5")
    assert "TitleScreen" in result.stdout


@pytest.mark.parametrize("how", ["--headless", "SDL_VIDEODRIVER=offscreen"])
def test_headless_needs_no_pyopengl_platform_in_the_environment(tmp_path: Path, how: str) -> None:
    """`--headless`, or SDL's offscreen driver alone, is enough: the game picks PyOpenGL's EGL platform."""
    env = {k: v for k, v in os.environ.items() if k not in ("SDL_VIDEODRIVER", "PYOPENGL_PLATFORM")}
    env.update(SDL_AUDIODRIVER="dummy", HOME=str(tmp_path), XDG_CONFIG_HOME=str(tmp_path / "c"),
               XDG_DATA_HOME=str(tmp_path / "d"))
    args = ["play", "--max-frames", "5"]
    if how == "--headless":
        args.append("--headless")
    else:
        env["SDL_VIDEODRIVER"] = "offscreen"
    result = subprocess.run([sys.executable, str(ROOT / "run_game.py"), *args], cwd=ROOT, env=env,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and "TitleScreen" in result.stdout, result.stdout + result.stderr


def test_bundled_songs_exist() -> None:
    charts = bundled_charts()
    assert len({song for song, _ in charts}) >= 3
    assert len(charts) >= 9


@pytest.mark.parametrize(("song", "difficulty"), bundled_charts())
def test_autoplay_every_bundled_chart_is_perfect(game, tmp_path: Path, song: str, difficulty: str) -> None:
    report_path = tmp_path / "report.json"
    game("demo", "--headless", "--autoplay", "--song", song, "--difficulty", difficulty, "--fps", "30",
         *FAST, "--report", str(report_path))
    report = read_report(report_path)
    assert report["chart"]["difficulty"] == difficulty
    assert_perfect(report)


def test_autoplay_from_a_stepmania_songs_folder(game, tmp_path: Path) -> None:
    songs, _ = scan_songs([BUNDLED])
    pack = tmp_path / "Songs" / "My Pack"
    shutil.copytree(songs[0].folder, pack / "Copied Song")
    report_path = tmp_path / "report.json"
    listing = game("songs", "--songs-dir", str(tmp_path / "Songs")).stdout
    assert "My Pack/Copied Song" in listing
    game("demo", "--headless", "--autoplay", "--songs-dir", str(tmp_path / "Songs"), "--song", "Copied Song",
         "--fps", "30", *FAST, "--report", str(report_path))
    assert_perfect(read_report(report_path))


def _sloppy_replay(path: Path) -> None:
    """Autoplay's inputs with deliberate timing errors of up to +-120 ms on every press."""
    songs, _ = scan_songs([BUNDLED])
    song = songs[0]
    chart = song.charts[-1]
    rng = random.Random(7)
    events = AutoplaySource(chart.notes).events
    shifted: list[PanelEvent] = []
    for e in events:
        jitter = rng.uniform(-0.12, 0.12) if e.pressed else 0.0
        shifted.append(e._replace(t=e.t + jitter))
    shifted.sort(key=lambda e: e.t)
    recorder = ReplayRecorder(ReplayHeader.for_chart(song, chart))
    recorder.extend(shifted)
    recorder.save(path)
    return song.name, chart.difficulty


def test_replay_is_frame_rate_independent_and_round_trips(game, tmp_path: Path) -> None:
    replay = tmp_path / "sloppy.jsonl"
    song, difficulty = _sloppy_replay(replay)
    reports = {}
    for fps in ("30", "240"):
        out = tmp_path / f"report_{fps}.json"
        record = tmp_path / f"recorded_{fps}.jsonl"
        game("demo", "--headless", "--replay", str(replay), "--song", song, "--difficulty", difficulty,
             "--fps", fps, *FAST, "--report", str(out), "--record", str(record))
        reports[fps] = read_report(out)
    again = tmp_path / "again.json"
    game("demo", "--headless", "--replay", str(tmp_path / "recorded_240.jsonl"), "--song", song,
         "--difficulty", difficulty, "--fps", "60", *FAST, "--report", str(again))
    reports["rerecorded"] = read_report(again)

    def judged(r: dict) -> dict:
        return {k: v for k, v in r.items() if k not in ("frames", "wall_s")}

    assert judged(reports["30"]) == judged(reports["240"]) == judged(reports["rerecorded"])
    j = reports["30"]["judgments"]
    assert j["W1"] < reports["30"]["chart"]["notes"], "the errors must show in the judgments"
    assert j["W3"] + j["W4"] + j["W5"] + j["Miss"] > 0


def test_corrupt_replay_is_one_clear_message(game, tmp_path: Path) -> None:
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"format": "cam2dance-replay", "version": 1}\n{"p": 0, "panel": 9, "down": tr')
    result = game("demo", "--headless", "--replay", str(bad), *FAST, expect=2)
    assert str(bad) in result.stderr and len(result.stderr.splitlines()) == 1 and "Traceback" not in result.stderr


def test_headless_frames_are_written(game, tmp_path: Path) -> None:
    frames = tmp_path / "frames"
    report = tmp_path / "r.json"
    song = bundled_charts()[0][0]
    game("demo", "--headless", "--autoplay", "--song", song, "--fps", "10", *FAST, "--frames-dir",
         str(frames), "--frame-every", "50", "--report", str(report))
    pngs = sorted(frames.glob("*.png"))
    assert len(pngs) >= 3
    assert json.loads(report.read_text())["frames"] >= 50 * (len(pngs) - 1)
