"""Command-line arguments: no prefix matching anywhere, every bad value refused before any work, in one line."""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import pytest

from game.bench.fuzz_cli import all_parsers, run_main
from game.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]
DEMO = ("demo", "--autoplay", "--headless", "--size", "16x16")


def _one_line_refusal(argv: list[str], *needles: str) -> str:
    outcome = run_main(argv, limit_s=30.0)
    assert outcome.problem is None, outcome
    assert outcome.code == 2, outcome
    lines = outcome.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in outcome.stdout + outcome.stderr, outcome
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def test_no_parser_matches_abbreviations() -> None:
    parsers = list(all_parsers())
    names = {p.prog for p in parsers}
    assert {"cam2dance", "cam2dance demo", "cam2dance bench", "python -m game.render.dancer_frames"} <= names
    assert all(not p.allow_abbrev for p in parsers), [p.prog for p in parsers if p.allow_abbrev]


@pytest.mark.parametrize("argv", [
    ["play", "--song", "X"],  # would have been --songs-dir
    ["songs", "--songs", "X"],
    ["demo", "--autoplay", "--songs", "X"],
    ["demo", "--autoplay", "--frame", "2"],  # --frames-dir or --frame-every
    ["render", "--stage", "simple", "--out", "x.png", "--shadow", "512"],
])
def test_abbreviated_options_are_refused(argv: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    _one_line_refusal(argv, "unrecognized arguments")


def test_every_numeric_option_is_checked_by_the_one_validator() -> None:
    """No option converts with bare int/float (which take nan, inf, 1e309 and 400-digit integers)."""
    for parser in all_parsers():
        for action in parser._actions:
            assert action.type not in (int, float), (parser.prog, action.option_strings)


@pytest.mark.parametrize("value", ["0", "-5", "nan", "inf", "-inf", "1e309", "1" * 400, "", "fast", "\udcff"])
def test_demo_fps_must_be_a_usable_number(value: str) -> None:
    start = time.perf_counter()
    line = _one_line_refusal([*DEMO, "--fps", value], "--fps")
    assert time.perf_counter() - start < 10.0, "refused before the song is played"
    assert len(line) < 300


@pytest.mark.parametrize(("argv", "needle"), [
    (["play", "--max-frames", "-1"], "--max-frames"),
    (["play", "--max-frames", "9" * 400], "--max-frames"),
    (["solo", "--size", "0x0"], "--size"),
    (["solo", "--size", "nanxnan"], "--size"),
    (["demo", "--autoplay", "--frame-every", "0"], "--frame-every"),
    (["render", "--stage", "simple", "--out", "x.png", "--time", "nan"], "--time"),
    (["render", "--stage", "simple", "--out", "x.png", "--shadow-size", "1" * 400], "--shadow-size"),
    (["calibrate", "--synthetic", "--cols", "1e9"], "--cols"),
    (["calibrate", "--synthetic", "--square", "-0.04"], "--square"),
    (["tracker-check", "--synthetic", "--report", "r.json", "--fps", "inf"], "--fps"),
    (["tracker-check", "--synthetic", "--report", "r.json", "--duration", "1e309"], "--duration"),
    (["autochart", "a.ogg", "--hop", "100"], "--hop"),
    (["bench", "--out", "b", "--size", "99999x99999"], "--size"),
    (["bench", "--out", "b", "--map-size", "nan"], "--map-size"),
])
def test_bad_numbers_of_every_command_are_one_line(argv: list[str], needle: str, tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # the relative outputs, were one accepted, land here
    _one_line_refusal(argv, needle)
    assert not any(tmp_path.iterdir()), "nothing is written"


def test_report_and_record_into_a_missing_folder_are_refused_before_playing(tmp_path: Path) -> None:
    missing = tmp_path / "no" / "such" / "folder"
    for option in ("--report", "--record"):
        start = time.perf_counter()
        _one_line_refusal([*DEMO, option, str(missing / "out.json")], option, "does not exist")
        assert time.perf_counter() - start < 10.0


@pytest.mark.parametrize("option", ["--report", "--record"])
def test_report_onto_a_fifo_or_folder_is_refused(tmp_path: Path, option: str) -> None:
    """(A FIFO stands for a device here: a write that got through would replace /dev/null itself, as root.)"""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    _one_line_refusal([*DEMO, option, str(fifo)], option, "not a regular file")
    _one_line_refusal([*DEMO, option, str(tmp_path)], option, "not a regular file")


def test_output_types_refuse_a_device_without_writing() -> None:
    from game.cli_args import output_dir, output_file

    for check in (output_file, output_dir):
        with pytest.raises(argparse.ArgumentTypeError):
            check(os.devnull)


def test_atomic_writes_never_replace_a_fifo_or_folder(tmp_path: Path) -> None:
    import stat

    from game.atomic import write_text_atomic

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for target in (fifo, tmp_path):
        with pytest.raises(OSError, match="not a regular file"):
            write_text_atomic(target, "x")
    assert stat.S_ISFIFO(fifo.stat().st_mode) and sorted(p.name for p in tmp_path.iterdir()) == ["fifo"]
    link = tmp_path / "link"
    link.symlink_to(fifo)
    write_text_atomic(link, "x")  # a link is replaced as a link (as before), its target untouched
    assert link.read_text() == "x" and stat.S_ISFIFO(fifo.stat().st_mode)


def test_frames_dir_must_be_a_folder(tmp_path: Path) -> None:
    _one_line_refusal([*DEMO, "--frames-dir", os.devnull], "--frames-dir", "not a folder")
    (tmp_path / "file").write_text("x")
    _one_line_refusal([*DEMO, "--frames-dir", str(tmp_path / "file" / "frames")], "--frames-dir", "not a folder")


def test_render_out_onto_a_fifo_is_refused(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "fifo")
    _one_line_refusal(["render", "--stage", "simple", "--out", str(tmp_path / "fifo")], "--out")


def test_replay_must_be_a_regular_file(tmp_path: Path) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    _one_line_refusal(["demo", "--headless", "--replay", str(fifo)], "--replay", "not a regular file")
    _one_line_refusal(["demo", "--headless", "--replay", str(tmp_path / "gone.jsonl")], "--replay", "not found")


def test_long_and_unprintable_values_are_cut_in_the_message() -> None:
    line = _one_line_refusal([*DEMO, "--fps", "9" * 5000])
    assert len(line) < 300


def test_a_song_name_that_is_not_text_prints_without_a_traceback(tmp_path: Path) -> None:
    """A name from argv in undecodable bytes (a lone surrogate) printed to a strict UTF-8 stdout."""
    outcome = run_main(["demo", "--autoplay", "--headless", "--song", "caf\udce9"], limit_s=60.0)
    assert outcome.problem is None and outcome.code == 2, outcome
    assert "no song matches" in outcome.stdout + outcome.stderr


def test_help_is_not_an_error() -> None:
    outcome = run_main(["demo", "--help"], limit_s=30.0)
    assert outcome.code == 0 and "--fps" in outcome.stdout


def test_valid_arguments_still_parse(tmp_path: Path) -> None:
    args = build_parser().parse_args(["demo", "--autoplay", "--headless", "--fps", "30", "--size", "160x90",
                                      "--report", str(tmp_path / "r.json"), "--frames-dir", str(tmp_path / "f" / "g"),
                                      "--frame-every", "5", "--songs-dir", str(tmp_path / "missing")])
    assert (args.fps, args.size, args.frame_every) == (30.0, (160, 90), 5)
    assert isinstance(args.report, Path) and args.songs_dir == [tmp_path / "missing"]
    assert isinstance(build_parser(), argparse.ArgumentParser)


def test_bench_sections_match_the_bench() -> None:
    from game.bench.run import BenchConfig
    from game.commands.bench import SECTIONS

    assert BenchConfig().sections == SECTIONS


def test_a_broken_bench_json_is_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "bench.json"
    bad.write_text('{"meta": ' + "[" * 100000)
    outcome = run_main(["bench", "--out", str(tmp_path / "out"), "--from-json", str(bad)])
    assert outcome.problem is None and outcome.code == 2, outcome
    assert len(outcome.stderr.splitlines()) == 1 and str(bad) in outcome.stderr


def test_stages_lists_a_stage_with_a_huge_number_as_broken(tmp_path: Path) -> None:
    import shutil

    stages = tmp_path / "stages"
    stages.mkdir()
    (tmp_path / "models").mkdir()
    shutil.copy(ROOT / "assets" / "models" / "simple_floor.glb", tmp_path / "models")
    (stages / "huge.toml").write_text(f'name = "huge"\n[[models]]\npath = "models/simple_floor.glb"\n'
                                      f'[camera]\nfov = {"1" * 400}\n')
    outcome = run_main(["stages", "--stages-dir", str(stages)])
    assert outcome.problem is None and outcome.code == 0, outcome
    broken = [line for line in outcome.stdout.splitlines() if line.startswith("BROKEN")]
    assert len(broken) == 1 and "huge.toml" in broken[0] and "camera.fov" in broken[0] and len(broken[0]) < 300


@pytest.mark.parametrize("module", ["game.content.songs", "game.content.sync_song"])
def test_module_command_lines_refuse_a_bad_folder_in_one_line(module: str, capsys) -> None:
    import importlib

    with pytest.raises(SystemExit) as caught:
        importlib.import_module(module).main([os.devnull])
    err = capsys.readouterr().err
    assert caught.value.code == 2 and len(err.splitlines()) == 1 and "not a folder" in err


def test_a_report_folder_gone_during_the_play_is_one_line(tmp_path: Path, capsys) -> None:
    """Checked before the play, the folder may still vanish before the end: one line each, exit 1."""
    from game.commands.demo import _save_outputs
    from game.input.replay import ReplayHeader, ReplayRecorder

    gone = tmp_path / "gone"
    args = argparse.Namespace(record=gone / "r.jsonl", report=gone / "r.json")
    recorder = ReplayRecorder(ReplayHeader("Song", "Hard", 9, "0" * 40, "2024-05-01T12:00:00+00:00", {}))
    assert _save_outputs(args, recorder, {"a": 1}) is True
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 2 and "cannot write the replay" in lines[0] and "cannot write the report" in lines[1]
