"""Fuzz stage TOML: every damaged stage file loads (with a finite camera) or raises StageError naming it."""

from __future__ import annotations

from pathlib import Path

from game.bench.fuzz import CASES, prepare, run_campaign
from game.stages.stage import load_stage


def test_damaged_stage_files(tmp_path: Path) -> None:
    campaign = prepare("stage", tmp_path)
    assert load_stage(campaign.path).models  # the base case is valid
    assert len(campaign.examples) == 5  # deep nesting, a NUL, a long name and a self-link among the examples
    result = run_campaign(campaign, CASES["stage"])
    assert result.cases >= CASES["stage"] + len(campaign.examples)
    assert result.failures == 0, result.first_failure
