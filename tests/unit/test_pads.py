"""The pad layout table is the one place the panels are described."""

import math

import numpy as np
import pytest

from game.chart.notes import PANEL_NAMES, PANELS
from game.chart.pads import DANCE_SINGLE, PAD_LAYOUTS
from game.dancer.layout import PANEL_XZ, PITCH, panel_under


def test_dance_single_is_the_game_layout() -> None:
    assert PAD_LAYOUTS["dance-single"] is DANCE_SINGLE
    assert (PANELS, PANEL_NAMES) == (4, ("left", "down", "up", "right"))
    assert DANCE_SINGLE.columns.sum() == 0.0  # the lane is centred on its middle
    assert np.all(np.diff(DANCE_SINGLE.columns) > 0)  # columns run left to right in panel order


def test_arrows_point_at_their_panel_on_the_mat() -> None:
    """A left-pointing arrow turned by a panel's rotation points the way that panel lies from the centre."""
    for panel in DANCE_SINGLE.panels:
        direction = np.array([-math.cos(panel.rotation), -math.sin(panel.rotation)])  # screen x right, y down
        mat_x, mat_z = panel.mat_xz  # seen from behind the dancer: their left (+x) is screen left, front is up
        np.testing.assert_allclose(direction, [-mat_x, -mat_z], atol=1e-12)


def test_each_panel_square_is_found_under_its_centre() -> None:
    np.testing.assert_allclose(PANEL_XZ, DANCE_SINGLE.mat_xz * PITCH)
    assert panel_under(PANEL_XZ).tolist() == list(range(PANELS))


def test_an_unknown_panel_name_names_the_panels() -> None:
    with pytest.raises(ValueError, match="dance-single has no panel 'centre'; panels: left, down, up, right"):
        DANCE_SINGLE.index("centre")
