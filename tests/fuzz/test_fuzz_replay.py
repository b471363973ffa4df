"""Fuzz replay files: every damaged file loads (and saves back unchanged) or raises one printable ReplayError line
naming the file; each field of the header and of an event takes every hostile value in turn."""

from __future__ import annotations

from pathlib import Path

from game.bench.fuzz import CASES, prepare, run_campaign
from game.bench.fuzz_saved import HOSTILE_VALUES
from game.input.replay import load_replay


def test_damaged_replays(tmp_path: Path) -> None:
    campaign = prepare("replay", tmp_path)
    assert len(load_replay(campaign.path).events) == 12  # the base case is valid
    assert len(campaign.examples) > 16 * len(HOSTILE_VALUES)  # the header's and an event's fields, each value
    result = run_campaign(campaign, CASES["replay"])
    assert result.cases >= CASES["replay"] + len(campaign.examples)
    assert result.failures == 0, result.first_failure
