"""The baked cloud noise of the sky (game.render.sky.cloud_noise): deterministic, in range, seamless."""

from __future__ import annotations

import numpy as np

from game.render.sky import cloud_noise


def test_the_noise_is_deterministic_and_spans_the_unit_range() -> None:
    a, b = cloud_noise(128, 8, 4), cloud_noise(128, 8, 4)
    assert a.dtype == np.float32 and a.shape == (128, 128)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, cloud_noise(128, 8, 4, seed=12))
    assert a.min() >= 0.0 and a.max() <= 1.0 and 0.4 < a.mean() < 0.6 and a.std() > 0.08


def test_the_noise_tiles_without_a_seam() -> None:
    n = cloud_noise(256, 8, 5)
    inside = np.abs(np.diff(n, axis=1)).mean()
    across_x = np.abs(n[:, 0] - n[:, -1]).mean()
    across_y = np.abs(n[0] - n[-1]).mean()
    assert across_x < 1.5 * inside and across_y < 1.5 * inside
