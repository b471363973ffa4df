"""Fuzz simfiles: every damaged .ssc/.sm loads as a Song or raises SongLoadError naming the file."""

from __future__ import annotations

from pathlib import Path

import pytest

from game.bench.fuzz import CASES, prepare, run_campaign
from game.chart.loader import load_song


@pytest.mark.parametrize(("target", "charts"), [("simfile_ssc", 2), ("simfile_sm", 1)])
def test_damaged_simfiles(tmp_path: Path, target: str, charts: int) -> None:
    campaign = prepare(target, tmp_path)
    assert len(load_song(campaign.path.parent).charts) == charts  # the base case is valid
    result = run_campaign(campaign, CASES[target])
    assert result.cases >= CASES[target]
    assert result.failures == 0, result.first_failure
