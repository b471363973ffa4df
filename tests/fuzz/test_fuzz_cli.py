"""Fuzz every command's arguments: hostile values exit non-zero with one line, no traceback, no hang."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from game.bench.fuzz_cli import (
    CLI_CASES,
    check_parser_case,
    command_cases,
    commands,
    hostile_paths,
    refused_values,
    run_cli_campaign,
    run_main,
    run_process,
)


def test_every_command_and_option_is_fuzzed(tmp_path: Path) -> None:
    """Every option with a checked type has values to refuse; the table reads the parser, so new ones count."""
    from game.cli import HANDLERS

    paths = hostile_paths(tmp_path)
    table = commands()
    assert set(table) == set(HANDLERS)
    typed = 0
    for name, parser in table.items():
        for action in parser._actions:
            if action.type is not None and not isinstance(action, argparse._HelpAction):
                assert refused_values(action, paths), (name, action.option_strings)
                typed += 1
    assert typed >= 30


def test_argument_fuzz(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    result = run_cli_campaign(tmp_path / "cli", CLI_CASES)
    assert result.cases >= CLI_CASES + len(command_cases(tmp_path / "cli"))
    assert result.failures == 0, result.first_failure
    assert result.slowest_case_ms < 60000


def test_real_processes_get_undecodable_arguments(tmp_path: Path) -> None:
    """Arguments as the OS hands them (bytes that are not UTF-8) to a real process."""
    os.mkfifo(tmp_path / "fifo")
    for argv in (["demo", "--autoplay", "--fps", "\udcff"], ["play", "--song\udcff", "x"],
                 ["render", "--stage", "simple", "--out", str(tmp_path / "fifo")]):
        outcome = run_process(argv, tmp_path / "home")
        assert check_parser_case(outcome) is None, outcome


def test_the_watchdog_stops_a_hang(monkeypatch) -> None:
    import time

    import game.cli

    monkeypatch.setattr(game.cli, "main", lambda argv: time.sleep(30))
    outcome = run_main(["demo"], limit_s=0.5)
    assert outcome.problem is not None and outcome.problem.startswith("hang") and outcome.seconds < 5
