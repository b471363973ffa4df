"""Fuzz settings files: every damaged file gives settings (defaults where broken) and warnings naming it."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings

from game.config import Settings, load_settings, settings_diff, settings_from_dict
from tests.fuzz.mutations import damaged

CASES = 3000
SETTINGS = b"""audio_offset_ms = -12.5
visual_delay_ms = 8.0
scroll_speed = 3.5
judge_preset = "itg"
judge_scale = 1.2
fail_enabled = false
volume = 0.5
width = 1920
height = 1080
fullscreen = true
vsync = false
default_stage = "campus"

[bindings.p1]
left = "a"
down = ["s", "down"]

[bindings.p2]
right = "l"
"""


def _check(path: Path, data: bytes) -> None:
    path.write_bytes(data)
    loaded, warnings = load_settings(path)
    assert isinstance(loaded, Settings)
    for warning in warnings:
        assert warning.startswith(f"{path}: "), warning
    # whatever was kept is valid: what would be saved reads back unchanged, without a warning
    assert settings_from_dict(tomllib.loads(tomli_w.dumps(settings_diff(loaded)))) == (loaded, [])


def test_damaged_settings_files(tmp_path: Path) -> None:
    path = tmp_path / "settings.toml"
    path.write_bytes(SETTINGS)
    assert load_settings(path)[1] == []  # the base case is valid

    @settings(max_examples=CASES, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(data=damaged(SETTINGS, nest=True))
    def check(data: bytes) -> None:
        _check(path, data)

    check()


@pytest.mark.parametrize("data", [b"volume = " + b"[" * 100000, b"bindings = " + b"{a=" * 100000])
def test_deeply_nested_settings_file(tmp_path: Path, data: bytes) -> None:
    _check(tmp_path / "settings.toml", data)
