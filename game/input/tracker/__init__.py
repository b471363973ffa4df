"""Foot tracking: the FootTracker interface and panel mapper, the mat geometry, the keyboard simulation.

The OpenCV parts (``markers``, ``calibrate``, ``stereo``) and the synthetic rig (``synthetic``,
``dancer_path``, ``check``: the virtual dancer as the performer) are imported from their modules, so solo
play never loads OpenCV, GL or the dancer for tracking.
"""

from game.input.tracker.interface import FEET, FeetFrame, FeetToPanels, FootTracker, MapperParams
from game.input.tracker.keyboard_sim import KeyboardFeet, keyboard_feet_source
from game.input.tracker.mat import PANEL_CENTERS, PANEL_SIZE, panel_at
from game.input.tracker.select import open_feet_input

__all__ = [
    "FEET",
    "PANEL_CENTERS",
    "PANEL_SIZE",
    "FeetFrame",
    "FeetToPanels",
    "FootTracker",
    "KeyboardFeet",
    "MapperParams",
    "keyboard_feet_source",
    "open_feet_input",
    "panel_at",
]
