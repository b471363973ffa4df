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
    campaign.path.write_bytes(data)
    assert load_settings(campaign.path)[1]  # a warning naming the file, not a RecursionError


def test_every_setting_gets_every_hostile_number(tmp_path: Path) -> None:
    from game.bench.fuzz import HOSTILE_NUMBERS, settings_examples
    from game.config import Settings

    examples = settings_examples()
    for name in Settings.__dataclass_fields__:
        for value in HOSTILE_NUMBERS:
            assert any(f"\n{name} = ".encode() + value + b"\n" in b"\n" + e for e in examples), (name, value)
    campaign = prepare("settings", tmp_path)
    for data in examples:
        campaign.path.write_bytes(data)
        assert campaign.check(campaign.path) is None, data[-80:]


def test_random_huge_numbers_in_random_settings(tmp_path: Path) -> None:
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from game.config import Settings

    campaign = prepare("settings", tmp_path)
    numbers = st.one_of(st.integers(min_value=10**300, max_value=10**4000).map(str),
                        st.integers(max_value=-10**300, min_value=-10**4000).map(str),
                        st.floats().map(repr),
                        st.integers(-10**20, 10**20).map(str))

    @settings(max_examples=300, deadline=None, database=None)
    @given(name=st.sampled_from(sorted(Settings.__dataclass_fields__)), value=numbers)
    def one(name: str, value: str) -> None:
        campaign.path.write_text(f"{name} = {value}\nvolume = 0.5\n")
        assert campaign.check(campaign.path) is None, (name, value[:60])
        loaded, warnings = load_settings(campaign.path)
        assert loaded.volume == 0.5 or name == "volume"

    one()
