"""Settings: the options' values round-trip through settings.toml; only differences are written."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

import pygame
import pytest

from game.config import (
    Settings,
    bind_key,
    effect_overrides,
    key_bindings,
    load_settings,
    save_settings,
    settings_diff,
)


def test_only_differences_are_written_and_read_back(tmp_path: Path) -> None:
    path = tmp_path / "cfg" / "settings.toml"  # the folder does not exist yet
    settings = Settings(audio_offset_ms=-12.5, shadow_quality="low", outlines=False, fullscreen=True)
    save_settings(settings, path)
    written = tomllib.loads(path.read_text())
    assert written == {"audio_offset_ms": -12.5, "shadow_quality": "low", "outlines": False, "fullscreen": True}
    loaded, warnings = load_settings(path)
    assert loaded == settings and not warnings
    save_settings(Settings(), path)
    assert path.read_text() == ""


def test_bad_graphics_value_is_a_warning_and_the_default() -> None:
    from game.config import settings_from_dict

    settings, warnings = settings_from_dict({"shadow_quality": "ultra", "outlines": "yes"})
    assert settings.shadow_quality == "stage" and settings.outlines is True
    assert len(warnings) == 2 and "shadow_quality" in warnings[0]


def test_binding_a_free_key_stores_only_that_override() -> None:
    overrides, moved = bind_key({}, 0, 0, pygame.K_a)
    assert overrides == {"p1": {"left": "a"}} and moved is None
    bindings = key_bindings(Settings(bindings=overrides))
    assert bindings.lookup(pygame.K_a) == (0, 0) and bindings.lookup(pygame.K_LEFT) is None


def test_binding_a_taken_key_swaps_the_two_actions() -> None:
    overrides, moved = bind_key({}, 0, 0, pygame.K_KP2)  # player 2's down
    assert moved == (1, 1)
    assert overrides == {"p1": {"left": "kp2"}, "p2": {"down": "left"}}
    bindings = key_bindings(Settings(bindings=overrides))
    assert bindings.lookup(pygame.K_KP2) == (0, 0) and bindings.lookup(pygame.K_LEFT) == (1, 1)
    back, moved = bind_key(overrides, 0, 0, pygame.K_LEFT)  # and back again: the defaults, nothing stored
    assert back == {} and moved == (1, 1)
    assert settings_diff(Settings(bindings=back)) == {}


def test_rebinding_the_same_key_changes_nothing() -> None:
    assert bind_key({}, 1, 2, pygame.K_KP8) == ({}, None)


def test_graphics_settings_become_effect_overrides() -> None:
    assert effect_overrides(Settings()) == {}
    low = effect_overrides(Settings(shadow_quality="low", outlines=False))
    assert low == {"shadow": {"map_size": 512, "filter": "bilinear"}, "toon": {"outline_width_px": 0.0}}


HUGE = "1" * 400  # an integer that float() cannot hold
NUMERIC = [f.name for f in dataclasses.fields(Settings)
           if type(getattr(Settings(), f.name)) in (int, float)]


@pytest.mark.parametrize("name", NUMERIC)
@pytest.mark.parametrize("value", [HUGE, f"-{HUGE}", "nan", "inf", "-inf", "true", "1e308"])
def test_unusable_numbers_in_every_setting_are_a_warning(tmp_path: Path, name: str, value: str) -> None:
    path = tmp_path / "settings.toml"
    other = "judge_scale = 1.5" if name != "judge_scale" else "volume = 0.25"
    path.write_text(f"{other}\n{name} = {value}\n")
    settings, warnings = load_settings(path)
    assert getattr(settings, name) == getattr(Settings(), name)
    assert settings != Settings(), "the good setting beside it is kept"
    assert len(warnings) == 1 and warnings[0].startswith(f"{path}: ") and name in warnings[0]
    assert len(warnings[0]) < 300


def test_minus_zero_is_zero(tmp_path: Path) -> None:
    path = tmp_path / "settings.toml"
    path.write_text("audio_offset_ms = -0.0\n")
    settings, warnings = load_settings(path)
    assert not warnings and math.copysign(1.0, settings.audio_offset_ms) == 1.0


BROKEN = b'scroll_speed = 3.0\nvolume = 0.5\naudio_offset_ms = 20.0\n[bindings.p1]\nleft = "a"\noops = = 1\n'


def _aside(folder: Path) -> list[Path]:
    return sorted(folder.glob("settings.toml.corrupt-*"))


@pytest.mark.parametrize("data", [BROKEN, b"volume = 0.5\n\xff\xfe\n", b"volume = " + b"[" * 100000])
def test_a_broken_settings_file_is_kept_aside_and_nothing_is_lost(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "settings.toml"
    path.write_bytes(data)
    settings, warnings = load_settings(path)
    assert settings == Settings()
    kept = _aside(tmp_path)
    assert len(kept) == 1 and kept[0].read_bytes() == data, "the player's file is kept, byte for byte"
    assert len(warnings) == 1 and str(path) in warnings[0] and kept[0].name in warnings[0]
    assert not path.exists()
    notices = save_settings(dataclasses.replace(settings, judge_scale=1.5), path)  # one option changed
    assert notices == []
    assert tomllib.loads(path.read_text()) == {"judge_scale": 1.5}
    assert _aside(tmp_path) == kept and kept[0].read_bytes() == data


def test_saving_over_a_file_broken_since_it_was_read_keeps_it(tmp_path: Path) -> None:
    path = tmp_path / "settings.toml"
    settings, _ = load_settings(path)  # no file yet
    path.write_bytes(BROKEN)  # the player edits it (with a typo) while the game runs
    notices = save_settings(dataclasses.replace(settings, volume=0.3), path)
    kept = _aside(tmp_path)
    assert len(kept) == 1 and kept[0].read_bytes() == BROKEN
    assert len(notices) == 1 and kept[0].name in notices[0]
    assert tomllib.loads(path.read_text()) == {"volume": 0.3}


def test_saving_keeps_the_entries_it_could_not_use(tmp_path: Path) -> None:
    """A value out of range, a setting of a newer version: still in the file after one option changes (an old
    version's scroll_speed is written as the speed mods it became)."""
    path = tmp_path / "settings.toml"
    path.write_text(f'volume = 5.0\nfuture_option = "x"\nscroll_speed = 3.0\njudge_scale = {HUGE}\n'
                    '[bindings.p1]\nleft = "no-such-key"\n')
    settings, warnings = load_settings(path)
    assert len(warnings) == 4 and settings.speed_p1 == settings.speed_p2 == "3x"
    save_settings(dataclasses.replace(settings, fail_enabled=False), path)
    written = tomllib.loads(path.read_text())
    assert written == {"volume": 5.0, "future_option": "x", "speed_p1": "3x", "speed_p2": "3x",
                       "judge_scale": int(HUGE), "bindings": {"p1": {"left": "no-such-key"}}, "fail_enabled": False}
    save_settings(dataclasses.replace(settings, volume=0.5, judge_scale=2.0), path)  # changed: the new values
    written = tomllib.loads(path.read_text())
    assert written["volume"] == 0.5 and written["judge_scale"] == 2.0 and written["future_option"] == "x"
    path.write_text(f"scroll_speed = {HUGE}\n")  # an old setting that cannot be used stays as it was
    settings, warnings = load_settings(path)
    save_settings(dataclasses.replace(settings, fail_enabled=False), path)
    assert tomllib.loads(path.read_text()) == {"scroll_speed": int(HUGE), "fail_enabled": False}


def _in_thread(call, limit_s: float = 10.0):
    import threading

    box: list = []

    def work() -> None:
        try:
            box.append((call(), None))
        except Exception as exc:  # noqa: BLE001 - handed to the test's thread
            box.append((None, exc))

    worker = threading.Thread(target=work, daemon=True)
    worker.start()
    worker.join(limit_s)
    assert box, f"still blocked after {limit_s} s"
    if box[0][1] is not None:
        raise box[0][1]
    return box[0][0]


def test_a_fifo_settings_file_neither_blocks_nor_is_replaced(tmp_path: Path) -> None:
    import os
    import stat

    path = tmp_path / "settings.toml"
    os.mkfifo(path)
    settings, warnings = _in_thread(lambda: load_settings(path))
    assert settings == Settings() and len(warnings) == 1 and "not a regular file" in warnings[0]
    with pytest.raises(OSError, match="not a regular file"):
        _in_thread(lambda: save_settings(Settings(volume=0.3), path))
    assert stat.S_ISFIFO(path.stat().st_mode)


def test_a_folder_named_like_the_settings_is_not_replaced(tmp_path: Path) -> None:
    path = tmp_path / "settings.toml"
    path.mkdir()
    (path / "mine").write_text("keep me")
    settings, warnings = load_settings(path)
    assert settings == Settings() and len(warnings) == 1 and "folder" in warnings[0]
    with pytest.raises(OSError):
        save_settings(Settings(volume=0.3), path)
    assert (path / "mine").read_text() == "keep me"
