"""Settings: the options' values round-trip through settings.toml; only differences are written."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pygame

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
