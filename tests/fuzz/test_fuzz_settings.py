"""Fuzz settings files: every damaged file gives settings (defaults where broken) and warnings naming it."""

from __future__ import annotations

from pathlib import Path

import pytest

from game.bench.fuzz import CASES, prepare, run_campaign
from game.config import load_settings


def test_damaged_settings_files(tmp_path: Path) -> None:
    campaign = prepare("settings", tmp_path)
    assert load_settings(campaign.path)[1] == []  # the base case is valid
    result = run_campaign(campaign, CASES["settings"])
    assert result.cases >= CASES["settings"] + len(campaign.examples)
    assert result.failures == 0, result.first_failure


@pytest.mark.parametrize("data", [b"volume = " + b"[" * 100000, b"bindings = " + b"{a=" * 100000])
def test_deeply_nested_settings_file(tmp_path: Path, data: bytes) -> None:
    campaign = prepare("settings", tmp_path)
    campaign.path.write_bytes(data)
    assert campaign.check(campaign.path) is None
    assert load_settings(campaign.path)[1]  # a warning naming the file, not a RecursionError
