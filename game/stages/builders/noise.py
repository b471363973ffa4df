"""Seeded noise for the builders: 3D value-noise fBm for shapes, tileable 2D spectral noise for textures.

Everything derives from a ``numpy.random.Generator`` seeded by the caller, so a seed gives the same numbers.
"""

from __future__ import annotations

import numpy as np

_TABLE = 256


class ValueNoise3:
    """Smooth 3D value noise in [-1, 1] on a unit lattice, from a seeded lattice table."""

    def __init__(self, seed: int) -> None:
        rng = np.random.default_rng(seed)
        self.values = rng.uniform(-1.0, 1.0, _TABLE)
        self.perm = rng.permutation(_TABLE)

    def _hash(self, ix: np.ndarray, iy: np.ndarray, iz: np.ndarray) -> np.ndarray:
        p = self.perm
        return self.values[p[(p[(p[ix & 255] + iy) & 255] + iz) & 255]]

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """Noise at each of the (N, 3) ``points``."""
        points = np.asarray(points, np.float64)
        cell = np.floor(points)
        f = points - cell
        w = f * f * (3.0 - 2.0 * f)  # smoothstep: continuous slope across cells
        i = cell.astype(np.int64)
        out = np.zeros(len(points))
        for dx in (0, 1):
            wx = w[:, 0] if dx else 1.0 - w[:, 0]
            for dy in (0, 1):
                wy = w[:, 1] if dy else 1.0 - w[:, 1]
                for dz in (0, 1):
                    wz = w[:, 2] if dz else 1.0 - w[:, 2]
                    out += wx * wy * wz * self._hash(i[:, 0] + dx, i[:, 1] + dy, i[:, 2] + dz)
        return out


def fbm(noise: ValueNoise3, points: np.ndarray, octaves: int = 4, lacunarity: float = 2.03,
        gain: float = 0.5) -> np.ndarray:
    """Fractal sum of ``octaves`` layers of ``noise`` (first layer amplitude 1, frequency 1)."""
    points = np.asarray(points, np.float64)
    total = np.zeros(len(points))
    amplitude, frequency = 1.0, 1.0
    for k in range(octaves):
        total += amplitude * noise(points * frequency + 17.31 * k)  # shifted per layer: no shared lattice
        amplitude *= gain
        frequency *= lacunarity
    return total


def tileable_noise(rng: np.random.Generator, size: int, beta: float = 2.0, low_cut: float = 1.0) -> np.ndarray:
    """A (size, size) periodic noise image normalised to [0, 1]: white noise shaped to a 1/f^beta spectrum."""
    white = rng.standard_normal((size, size))
    fy = np.fft.fftfreq(size)[:, None] * size
    fx = np.fft.rfftfreq(size)[None, :] * size
    radius = np.hypot(fx, fy)
    shape = np.where(radius >= low_cut, np.maximum(radius, 1.0) ** (-beta / 2.0), 0.0)
    field = np.fft.irfft2(np.fft.rfft2(white) * shape, s=(size, size))
    lo, hi = np.percentile(field, (0.5, 99.5))
    return np.clip((field - lo) / (hi - lo), 0.0, 1.0)
