"""Toon ramps: deterministic presets, the shipped PNGs, the NEAREST lookup rule and bad input (no GL)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from game.render.ramps import (
    ASSET_DIR,
    RampError,
    band_ramp,
    count_bands,
    diffuse_ramp,
    flat_ramp,
    load_ramp,
    preset_ramps,
    ramp_lookup,
    save_ramp,
    specular_ramp,
    validate_ramp,
)


@pytest.mark.parametrize("bands", [2, 3, 4, 5])
@pytest.mark.parametrize("make", [diffuse_ramp, specular_ramp])
def test_presets_have_the_asked_bands_from_dark_to_full(make, bands: int) -> None:
    ramp = make(bands)
    assert ramp.shape == (256, 4) and ramp.dtype == np.uint8
    assert count_bands(ramp) == bands
    assert ramp[0, :3].tolist() == [0, 0, 0] and ramp[-1, :3].tolist() == [255, 255, 255]
    assert np.all(np.diff(ramp[:, 0].astype(int)) >= 0) and np.all(ramp[:, 3] == 255)
    assert np.array_equal(ramp, make(bands)), "generation is deterministic"


def test_band_boundaries_lie_on_texel_edges() -> None:
    # diffuse edges at (k/n)^1.5; the band of a texel is decided by its centre
    ramp = diffuse_ramp(3, width=100)
    starts = [0, *(int(i) + 1 for i in np.nonzero(np.any(ramp[1:] != ramp[:-1], axis=1))[0])]
    # (1/3)^1.5 = 0.192: texel 19 (centre 0.195) is the first above it; (2/3)^1.5 = 0.544: texel 54
    assert starts == [0, 19, 54]
    assert ramp[[0, 19, 54], 0].tolist() == [0, 128, 255]


@pytest.mark.parametrize("bands", [1, 6])
def test_generated_ramps_have_two_to_five_bands(bands: int) -> None:
    with pytest.raises(RampError, match="2 to 5 bands"):
        diffuse_ramp(bands)


def test_shipped_pngs_are_the_presets() -> None:
    presets = preset_ramps()
    assert {"diffuse_2band.png", "diffuse_3band.png", "diffuse_4band.png", "specular_2band.png",
            "specular_off.png"} <= set(presets)
    for name, ramp in presets.items():
        assert np.array_equal(load_ramp(ASSET_DIR / name), ramp), f"{name} is stale: run python -m game.render.ramps"
    assert count_bands(presets["specular_off.png"]) == 1 and not presets["specular_off.png"][:, :3].any()


def test_nearest_lookup_rule() -> None:
    ramp = band_ramp([0.0, 1.0], [0.5], width=4)  # texels 0, 0, 255, 255
    u = np.array([-1.0, 0.0, 0.49, 0.5, 0.99, 1.0, 7.0])
    assert ramp_lookup(ramp, u)[:, 0].tolist() == [0, 0, 0, 1, 1, 1, 1]  # floor(u*W), clamped to the edge


def test_save_and_load_round_trip(tmp_path) -> None:
    ramp = band_ramp([0.1, 0.6, 0.9], width=32, color=(1.0, 0.5, 0.25))
    path = tmp_path / "warm.png"
    save_ramp(path, ramp)
    assert np.array_equal(load_ramp(path), ramp)
    assert np.array_equal(load_ramp(str(path)), ramp)
    assert np.array_equal(load_ramp(ramp), ramp)


def test_a_taller_image_uses_its_top_row(tmp_path) -> None:
    from PIL import Image

    rows = np.zeros((4, 8, 4), np.uint8)
    rows[0] = flat_ramp(1.0, 8)
    Image.fromarray(rows).save(tmp_path / "tall.png")
    assert np.array_equal(load_ramp(tmp_path / "tall.png"), flat_ramp(1.0, 8))


def test_bad_files_name_the_file(tmp_path) -> None:
    with pytest.raises(RampError, match=r"missing\.png: ramp file not found"):
        load_ramp(tmp_path / "missing.png")
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"\x89PNG but not really")
    with pytest.raises(RampError, match=r"junk\.png: not a readable image"):
        load_ramp(junk)


@pytest.mark.parametrize(("array", "message"), [
    (np.zeros((8, 3), np.uint8), "shape"),
    (np.zeros((8,), np.uint8), "shape"),
    (np.zeros((8, 4), np.float32), "uint8"),
    (np.zeros((0, 4), np.uint8), "width"),
])
def test_bad_arrays_are_rejected(array: np.ndarray, message: str) -> None:
    with pytest.raises(RampError, match=message):
        validate_ramp(array, "test")


@pytest.mark.parametrize(("levels", "edges"), [([0.0, 1.0], [1.2]), ([0.0, 1.0, 0.5], [0.6, 0.3]),
                                               ([0.0, 2.0], None), ([], None)])
def test_bad_band_specs_are_rejected(levels, edges) -> None:
    with pytest.raises(RampError):
        band_ramp(levels, edges)


@given(st.lists(st.floats(0.0, 1.0), min_size=2, max_size=5), st.integers(16, 512))
def test_each_band_holds_its_level(levels: list[float], width: int) -> None:
    ramp = band_ramp(levels, None, width)
    n = len(levels)
    centres = (np.arange(n) + 0.5) / n  # the middle of every band
    assert np.allclose(ramp_lookup(ramp, centres)[:, 0], np.round(np.array(levels) * 255) / 255)
    assert count_bands(ramp) <= n
