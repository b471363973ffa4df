"""The Utah teapot tessellated from its Bezier patches (``teapot_data``), and a trefoil torus knot.

Each bicubic patch is evaluated on an n x n grid; vertices that patches share are welded so the loader's
smooth normals run across patch seams, and the triangles that collapse at the lid's and bottom's poles are
dropped. The teapot is turned to y up and stands on y = 0.
"""

from __future__ import annotations

from math import comb

import numpy as np

from game.stages.builders.shapes import Surface
from game.stages.builders.teapot_data import PATCHES, POINTS


def _bernstein(t: np.ndarray) -> np.ndarray:
    """(len(t), 4) cubic Bernstein weights."""
    t = np.asarray(t, np.float64)[:, None]
    k = np.arange(4)[None, :]
    return np.array([comb(3, i) for i in range(4)])[None, :] * t ** k * (1.0 - t) ** (3 - k)


def weld(positions: np.ndarray, faces: np.ndarray, decimals: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices equal to ``decimals`` places; drop triangles that lose a corner to the merge."""
    unique, first, inverse = np.unique(np.round(positions, decimals), axis=0, return_index=True,
                                       return_inverse=True)
    faces = inverse.reshape(-1)[faces]
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    return positions[first], faces[keep]


def teapot(segments: int = 14) -> Surface:
    """The teapot (about 3.15 units tall, spout towards +x) with ``segments`` x ``segments`` quads a patch."""
    control = np.asarray(POINTS, np.float64)[:, [0, 2, 1]] * [1.0, 1.0, -1.0]  # z-up data to y-up (a rotation)
    basis = _bernstein(np.linspace(0.0, 1.0, segments + 1))
    n = segments + 1
    grid = np.arange(n * n).reshape(n, n)
    quad = np.stack([grid[:-1, :-1], grid[1:, :-1], grid[1:, 1:], grid[:-1, 1:]], -1).reshape(-1, 4)
    positions, faces = [], []
    for k, patch in enumerate(PATCHES):
        cp = control[np.asarray(patch) - 1].reshape(4, 4, 3)
        points = np.einsum("ui,vj,ijc->uvc", basis, basis, cp).reshape(-1, 3)
        positions.append(points)
        faces.append(k * n * n + np.concatenate([quad[:, [0, 2, 1]], quad[:, [0, 3, 2]]]))
    points, triangles = weld(np.concatenate(positions), np.concatenate(faces))
    return Surface(points, triangles)


def torus_knot(p: int = 2, q: int = 3, radius: float = 1.0, tube: float = 0.32, segments: int = 300,
               sides: int = 24) -> Surface:
    """A (p, q) torus knot tube (trefoil by default) round the y axis, framed by parallel transport."""
    t = np.arange(segments) * 2 * np.pi / segments
    r = radius * (2.0 + np.cos(q * t)) / 3.0
    curve = np.stack([r * np.cos(p * t), radius * np.sin(q * t) / 3.0 * 1.2, r * np.sin(p * t)], axis=1)
    tangent = np.roll(curve, -1, axis=0) - np.roll(curve, 1, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.zeros_like(curve)
    n = np.cross(tangent[0], [0.0, 1.0, 0.0])
    for i in range(segments):  # carry the frame along the curve without twisting
        n = n - tangent[i] * np.dot(n, tangent[i])
        n /= np.linalg.norm(n)
        normal[i] = n
    binormal = np.cross(tangent, normal)
    # the frame need not close after one loop: spread the mismatch angle evenly along the curve
    mismatch = np.arctan2(np.dot(np.cross(normal[-1], normal[0]), tangent[0]), np.dot(normal[-1], normal[0]))
    twist = mismatch * np.arange(segments) / segments
    angle = np.arange(sides) * 2 * np.pi / sides
    a = angle[None, :] + twist[:, None]
    ring = (np.cos(a)[..., None] * normal[:, None, :] + np.sin(a)[..., None] * binormal[:, None, :])
    points = (curve[:, None, :] + tube * ring).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(segments), np.arange(sides), indexing="ij")
    v00, v10 = i * sides + j, ((i + 1) % segments) * sides + j
    v01, v11 = i * sides + (j + 1) % sides, ((i + 1) % segments) * sides + (j + 1) % sides
    faces = np.concatenate([np.stack([v00, v01, v11], -1).reshape(-1, 3), np.stack([v00, v11, v10], -1).reshape(-1, 3)])
    return Surface(points, faces)
