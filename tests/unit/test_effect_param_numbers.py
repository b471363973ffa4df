"""Effect parameters from a stage file go through the one validator: a 400-digit integer is one clear error."""

from __future__ import annotations

import pytest

from game.render.effects.shadow import ShadowParams
from game.render.effects.toon import parse_params

HUGE = int("1" * 400)


@pytest.mark.parametrize(("params", "message"), [
    ({"bias_slope": HUGE}, "bias_slope must be a finite number >= 0, got an integer of 400 digits"),
    ({"light_size": -HUGE}, "light_size must be a finite number"),
    ({"map_size": HUGE}, "map_size must be one of"),
    ({"poisson_taps": -HUGE}, "poisson_taps must be 1..64"),
    ({"map_size": 1024.0}, None),  # TOML may write an integer as a float
])
def test_shadow_params(params: dict, message: str | None) -> None:
    if message is None:
        assert ShadowParams.parse(params).map_size == 1024
        return
    with pytest.raises(ValueError, match=message) as caught:
        ShadowParams.parse(params)
    assert len(str(caught.value)) < 200


@pytest.mark.parametrize("params", [{"outline_color": [HUGE, 0, 0]}, {"outline_width_px": HUGE},
                                    {"crease_deg": -HUGE}, {"outline_color": [float("nan"), 0, 0]}])
def test_toon_params(params: dict) -> None:
    with pytest.raises(ValueError, match="toon effect: ") as caught:
        parse_params(params)
    assert len(str(caught.value)) < 700
