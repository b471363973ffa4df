"""Fuzz replay files: every damaged file loads or raises ReplayError naming the file."""

from __future__ import annotations

from pathlib import Path

from game.bench.fuzz import CASES, prepare, run_campaign
from game.input.replay import load_replay


def test_damaged_replays(tmp_path: Path) -> None:
    campaign = prepare("replay", tmp_path)
    assert len(load_replay(campaign.path).events) == 12  # the base case is valid
    result = run_campaign(campaign, CASES["replay"])
    assert result.cases >= CASES["replay"] + len(campaign.examples)
    assert result.failures == 0, result.first_failure
