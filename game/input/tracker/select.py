"""Choosing the feet's source for a play: the stereo cameras when they exist and are calibrated, else
the keyboard simulation (``solo`` never probes). OpenCV is imported only when cameras are probed."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from game.input.keyboard import KeyBindings
from game.input.tracker.interface import FeetToPanels
from game.input.tracker.keyboard_sim import KeyboardFeet, keyboard_feet_source

CALIBRATION_FILE = "tracker_calibration.json"  # in the user's config folder


def open_feet_input(solo: bool, bindings: KeyBindings, clock: Callable[[], float], calibration: Path,
                    players: int = 1, probe: Callable[[], bool] | None = None
                    ) -> tuple[KeyboardFeet | None, FeetToPanels, str | None]:
    """(keyboard feeder or None, the InputSource, a one-line note for the player or None).

    With cameras the feeder is None (keys do nothing); without, keys drive the simulated feet.
    """
    if not solo:
        from game.input.tracker.rig_calibration import CalibrationError, StereoCalibration
        from game.input.tracker.stereo import CameraFootTracker, StereoTracker, probe_cameras

        if not (probe or probe_cameras)():
            note = "no stereo cameras found: playing with the keyboard simulation"
        elif not calibration.exists():
            note = f"{calibration}: no stereo calibration (run 'calibrate'): playing with the keyboard simulation"
        else:
            try:
                tracker = StereoTracker(StereoCalibration.load(calibration), players)
                return None, FeetToPanels(CameraFootTracker(tracker, clock)), None
            except CalibrationError as exc:
                note = f"{exc}: playing with the keyboard simulation"
        feet, source = keyboard_feet_source(bindings)
        return feet, source, note
    feet, source = keyboard_feet_source(bindings)
    return feet, source, None
