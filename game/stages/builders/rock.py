"""The rock generator: a box, subdivided, rounded, then broken up by layered noise (optionally bent).

Every stone gets its own noise offset, taper and lean from the caller's seeded generator, so no two are
alike. The box is ``size = (width x, height y, depth z)`` metres, centred on x and z with its base at y = 0.
Texture coordinates are a planar projection of the undisplaced surface (no seams, so smooth normals).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from game.stages.builders.noise import ValueNoise3, fbm

NOISE_SEED = 20061  # one lattice for every stone; each stone samples it at its own random offset


@dataclass
class Rock:
    """One stone's surface: (N, 3) positions, (M, 3) faces (outward), (N, 2) texture coordinates."""

    positions: np.ndarray
    faces: np.ndarray
    uvs: np.ndarray

    def transformed(self, matrix: np.ndarray) -> Rock:
        """The rock moved by a 4x4 matrix."""
        points = self.positions @ matrix[:3, :3].T + matrix[:3, 3]
        return Rock(points, self.faces, self.uvs)


@dataclass(frozen=True)
class RockStyle:
    """How a stone is worked: ``roughness`` is the fine noise amplitude (m), ``bulge`` the broad one."""

    density: float = 4.0  # grid cells per metre
    rounding: float = 0.12  # edge radius as a fraction of the smallest side
    roughness: float = 0.03
    bulge: float = 0.08
    taper: float = 0.0  # fraction the width and depth shrink by at the top
    lean_deg: float = 0.0  # largest random lean from vertical
    bend_radius: float | None = None  # bend the x axis round a circle of this radius (lintels), centre at -z


def _box_lattice(counts: tuple[int, int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Integer lattice points on the surface of a (nx, ny, nz)-cell box, and its triangles (unoriented)."""
    points, quads = [], []
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        nu, nv = counts[u], counts[v]
        gu, gv = np.meshgrid(np.arange(nu + 1), np.arange(nv + 1), indexing="ij")
        for side in (0, counts[axis]):
            grid = np.zeros((nu + 1, nv + 1, 3), np.int64)
            grid[..., axis], grid[..., u], grid[..., v] = side, gu, gv
            base = sum(len(p) for p in points)
            points.append(grid.reshape(-1, 3))
            idx = base + np.arange((nu + 1) * (nv + 1)).reshape(nu + 1, nv + 1)
            quads.append(np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4))
    lattice, inverse = np.unique(np.concatenate(points), axis=0, return_inverse=True)
    q = inverse.reshape(-1)[np.concatenate(quads)]
    return lattice, np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])


def _orient_outward(points: np.ndarray, faces: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Flip the triangles whose normal points towards ``centre`` (the points form a convex box)."""
    a, b, c = (points[faces[:, i]] for i in range(3))
    inward = np.einsum("ij,ij->i", np.cross(b - a, c - a), (a + b + c) / 3 - centre) < 0
    faces = faces.copy()
    faces[inward] = faces[inward][:, [0, 2, 1]]
    return faces


def _bend(points: np.ndarray, radius: float) -> np.ndarray:
    """Wrap x round a circle of ``radius`` centred at (0, y, -radius): arc length x, outward +z."""
    angle = points[:, 0] / radius
    rr = radius + points[:, 2]
    return np.stack([rr * np.sin(angle), points[:, 1], rr * np.cos(angle) - radius], axis=1)


def make_rock(rng: np.random.Generator, size: tuple[float, float, float], style: RockStyle) -> Rock:
    """One stone of ``size`` in ``style``; consumes a few numbers from ``rng``."""
    size_arr = np.asarray(size, np.float64)
    counts = tuple(max(2, int(round(s * style.density))) for s in size_arr)
    lattice, faces = _box_lattice(counts)
    half = size_arr / 2
    p = lattice / np.asarray(counts) * size_arr - half  # centred box
    r = style.rounding * float(size_arr.min())
    inner = half - r
    q = np.clip(p, -inner, inner)
    d = p - q
    n = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    p = q + r * n
    uv_offset = rng.uniform(0.0, 8.0, 2)
    uvs = np.stack([p[:, 0] + p[:, 2], p[:, 1] + 0.5 * (p[:, 0] - p[:, 2])], axis=1) / 2.0 + uv_offset
    offset = rng.uniform(-500.0, 500.0, 3)
    noise = ValueNoise3(NOISE_SEED)
    broad = style.bulge * fbm(noise, p / 1.8 + offset, octaves=2)
    fine = style.roughness * fbm(noise, p / 0.35 + offset, octaves=4)
    p = p + n * (broad + fine)[:, None]
    p[:, 1] += half[1]  # base at y = 0
    if style.taper:
        shrink = 1.0 - style.taper * rng.uniform(0.6, 1.0) * np.clip(p[:, 1] / size_arr[1], 0.0, 1.0)
        p[:, [0, 2]] *= shrink[:, None]
    if style.bend_radius is not None:
        p = _bend(p, style.bend_radius)
    if style.lean_deg:
        ax, az = np.radians(rng.uniform(-style.lean_deg, style.lean_deg, 2))
        p[:, 0] += np.tan(az) * p[:, 1]
        p[:, 2] += np.tan(ax) * p[:, 1]
    # orientation is fixed on the convex unit lattice: every later step keeps it (small, smooth, det > 0)
    faces = _orient_outward(lattice / np.asarray(counts) - 0.5, faces, np.zeros(3))
    return Rock(p, faces.astype(np.int64), uvs)


def merge_rocks(rocks: list[Rock]) -> Rock:
    """All rocks as one surface (faces re-indexed)."""
    offsets = np.cumsum([0] + [len(r.positions) for r in rocks[:-1]])
    return Rock(np.concatenate([r.positions for r in rocks]),
                np.concatenate([r.faces + o for r, o in zip(rocks, offsets, strict=True)]),
                np.concatenate([r.uvs for r in rocks]))
