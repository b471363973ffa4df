"""Fuzz simfiles: every damaged .ssc/.sm loads as a Song (notes finite, in order, within a day, some to hit) or
raises one short SongLoadError line naming the file, within two seconds."""

from __future__ import annotations

from pathlib import Path

import pytest

from game.bench.fuzz import CASES, prepare, run_campaign
from game.chart.loader import load_song


@pytest.mark.parametrize(("target", "charts"), [("simfile_ssc", 2), ("simfile_sm", 1)])
def test_damaged_simfiles(tmp_path: Path, target: str, charts: int) -> None:
    campaign = prepare(target, tmp_path)
    assert len(load_song(campaign.path.parent).charts) == charts  # the base case is valid
    assert len(campaign.examples) >= 20  # issue 14's huge numbers, many tags, a dense line, a huge row and file
    result = run_campaign(campaign, CASES[target])
    assert result.cases >= CASES[target] + len(campaign.examples)
    assert result.failures == 0, result.first_failure


@pytest.mark.parametrize("target", ["simfile_ssc", "simfile_sm"])
def test_the_examples_are_refused_or_sound_each_quickly(tmp_path: Path, target: str) -> None:
    """The explicit examples alone (issue 14's classes), each checked by the campaign's own check."""
    campaign = prepare(target, tmp_path)
    for data in campaign.examples:
        campaign.path.write_bytes(data)
        assert campaign.check(campaign.path) is None, data[:120]
