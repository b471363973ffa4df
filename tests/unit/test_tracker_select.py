"""Choosing the feet's source: cameras when present and calibrated, else the keyboard simulation."""

from __future__ import annotations

from game.input.keyboard import KeyBindings, key_code
from game.input.tracker.keyboard_sim import KeyboardFeet
from game.input.tracker.select import open_feet_input


def never_called() -> bool:
    raise AssertionError("solo must not probe for cameras")


def test_solo_never_probes_and_plays_with_the_simulated_feet(tmp_path):
    feet, source, note = open_feet_input(True, KeyBindings.default(), lambda: 0.0, tmp_path / "c.json",
                                         probe=never_called)
    assert isinstance(feet, KeyboardFeet) and note is None
    feet.feed(key_code("up"), True, 0.5)
    assert [(e.panel, e.pressed, e.t) for e in source.poll(1.0)] == [(2, True, 0.5)]


def test_without_cameras_or_calibration_it_says_so_in_one_line(tmp_path):
    path = tmp_path / "tracker_calibration.json"
    _, _, note = open_feet_input(False, KeyBindings.default(), lambda: 0.0, path, probe=lambda: False)
    assert note == "no stereo cameras found: playing with the keyboard simulation"
    feet, _, note = open_feet_input(False, KeyBindings.default(), lambda: 0.0, path, probe=lambda: True)
    assert isinstance(feet, KeyboardFeet) and str(path) in note and "\n" not in note
    path.write_text("{not json", encoding="utf-8")
    _, _, note = open_feet_input(False, KeyBindings.default(), lambda: 0.0, path, probe=lambda: True)
    assert note.startswith(f"{path}: not a stereo calibration file")
