"""Fuzz the scores file: every damaged file loads as sound tables that save back unchanged, or is set aside whole
with one warning naming it; each field of it takes every hostile value in turn."""

from __future__ import annotations

import json
from pathlib import Path

from game.bench.fuzz import CASES, prepare, run_campaign
from game.bench.fuzz_saved import HOSTILE_STRINGS, HOSTILE_VALUES, field_cases
from game.scores import ScoreBook
from game.services import UserDirs


def test_damaged_scores_files(tmp_path: Path) -> None:
    campaign = prepare("scores", tmp_path)
    book = ScoreBook.load(UserDirs(tmp_path / "config", tmp_path))
    assert not book.warnings and sum(map(len, book.tables.values())) == 3  # the base case is valid
    result = run_campaign(campaign, CASES["scores"])
    assert result.cases >= CASES["scores"] + len(campaign.examples)
    assert result.failures == 0, result.first_failure


def test_every_field_takes_every_hostile_value() -> None:
    doc = {"a": 1, "b": {"c": [2.5, "x"]}}
    cases = field_cases([doc, {"later": 0}], mutable=1)
    # values: a, b, b.c, b.c[0], b.c[1]; keys: a, b, c (list items have none); the second line is left alone
    assert len(cases) == 5 * len(HOSTILE_VALUES) + 3 * len(HOSTILE_STRINGS)
    assert all(case.endswith(b'\n{"later": 0}\n') for case in cases)
    assert b'{"a": ' + b"9" * 309 + b', "b": {"c": [2.5, "x"]}}\n{"later": 0}\n' in cases
    assert b'{"a": 1, "b": {"\\ud800": [2.5, "x"]}}\n{"later": 0}\n' in cases
    first_lines = [case.split(b"\n")[0] for case in cases]
    assert json.dumps(doc).encode() not in first_lines and len(set(first_lines)) == len(cases)  # each one differs
