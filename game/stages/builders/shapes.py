"""Primitive surfaces for the campus and showcase builders: boxes, extruded prisms, roofs, round solids.

A ``Surface`` is positions, outward triangles and optional texture coordinates. Flat-shaded solids give each
face its own vertices (the loader's computed normals then stay crisp); round solids share vertices so they
shade smoothly. Wall uvs are in bays (u) and storeys (v), so a facade texture of one window repeats per bay.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh


@dataclass
class Surface:
    """(N, 3) positions, (M, 3) faces (counter-clockwise seen from outside), optional (N, 2) uvs."""

    positions: np.ndarray
    faces: np.ndarray
    uvs: np.ndarray | None = None

    def moved(self, offset: tuple[float, float, float] = (0.0, 0.0, 0.0), yaw_deg: float = 0.0,
              scale: float | tuple[float, float, float] = 1.0) -> Surface:
        """Scaled, turned about y by ``yaw_deg``, then shifted by ``offset``."""
        c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
        rotation = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        points = (self.positions * np.asarray(scale, np.float64)) @ rotation.T + np.asarray(offset, np.float64)
        return Surface(points, self.faces, self.uvs)


def merge(surfaces: list[Surface]) -> Surface:
    """One surface from many; uvs are kept only when every part has them."""
    offsets = np.cumsum([0] + [len(s.positions) for s in surfaces[:-1]])
    uvs = None
    if all(s.uvs is not None for s in surfaces):
        uvs = np.concatenate([s.uvs for s in surfaces])
    return Surface(np.concatenate([s.positions for s in surfaces]),
                   np.concatenate([s.faces + o for s, o in zip(surfaces, offsets, strict=True)]), uvs)


def _quad(corners: np.ndarray, uv: np.ndarray) -> Surface:
    return Surface(np.asarray(corners, np.float64), np.array([[0, 1, 2], [0, 2, 3]]), np.asarray(uv, np.float64))


def walls(polygon: list[tuple[float, float]], y0: float, y1: float, bay: float = 3.0, storey: float = 3.5) -> Surface:
    """The vertical sides of a polygon (x, z corners, in ``rect``'s turning order) from y0 to y1."""
    quads, run = [], 0.0
    points = [np.asarray(p, np.float64) for p in polygon]
    for a, b in zip(points, points[1:] + points[:1], strict=True):
        length = float(np.linalg.norm(b - a))
        u0, u1 = run / bay, (run + round(length / bay) * bay) / bay if length >= bay else (run + length) / bay
        corners = [[b[0], y0, b[1]], [a[0], y0, a[1]], [a[0], y1, a[1]], [b[0], y1, b[1]]]
        v0, v1 = y0 / storey, y1 / storey
        quads.append(_quad(np.array(corners), np.array([[u1, v0], [u0, v0], [u0, v1], [u1, v1]])))
        run += round(length / bay) * bay if length >= bay else length
    return merge(quads)


def cap(polygon: list[tuple[float, float]], y: float, up: bool = True) -> Surface:
    """A flat convex polygon at height ``y`` (facing up or down), uvs in metres."""
    points = np.array([[x, y, z] for x, z in polygon], np.float64)
    n = len(points)
    faces = np.array([[0, i + 1, i] for i in range(1, n - 1)])  # with rect's corner order this faces up
    if not up:
        faces = faces[:, [0, 2, 1]]
    return Surface(points, faces, points[:, [0, 2]].copy())


def rect(cx: float, cz: float, w: float, d: float) -> list[tuple[float, float]]:
    """A w x d rectangle centred at (cx, cz): corners turning from +x towards +z (the order walls expect)."""
    return [(cx - w / 2, cz - d / 2), (cx + w / 2, cz - d / 2), (cx + w / 2, cz + d / 2), (cx - w / 2, cz + d / 2)]


def box(size: tuple[float, float, float], centre: tuple[float, float, float]) -> Surface:
    """A flat-shaded box with metre uvs."""
    w, h, d = size
    cx, cy, cz = centre
    footprint = rect(cx, cz, w, d)
    return merge([walls(footprint, cy - h / 2, cy + h / 2, 1.0, 1.0), cap(footprint, cy + h / 2),
                  cap(footprint, cy - h / 2, up=False)])


def gable_roof(width: float, length: float, rise: float, base_y: float, centre: tuple[float, float],
               overhang: float = 0.4) -> Surface:
    """A pitched roof over a ``width`` (x) by ``length`` (z) block: two slopes and two gable ends."""
    cx, cz = centre
    hw, hl = width / 2 + overhang, length / 2 + overhang
    top = base_y + rise
    ridge_a, ridge_b = np.array([cx, top, cz - hl]), np.array([cx, top, cz + hl])
    eaves = {key: np.array([cx + sx * hw, base_y, cz + sz * hl]) for key, (sx, sz) in
             {"lf": (-1, 1), "rf": (1, 1), "lb": (-1, -1), "rb": (1, -1)}.items()}
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float64)
    parts = [_quad(np.array([eaves["lb"], eaves["lf"], ridge_b, ridge_a]), uv),
             _quad(np.array([eaves["rf"], eaves["rb"], ridge_a, ridge_b]), uv),
             Surface(np.array([eaves["lf"], eaves["rf"], ridge_b]), np.array([[0, 1, 2]]), uv[:3]),
             Surface(np.array([eaves["rb"], eaves["lb"], ridge_a]), np.array([[0, 1, 2]]), uv[:3])]
    return merge(parts)


def cylinder(radius: float, height: float, sections: int = 24, base: tuple[float, float, float] = (0, 0, 0),
             top_radius: float | None = None) -> Surface:
    """A smooth-sided cylinder (or cone frustum) standing on ``base``, with flat caps."""
    mesh = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=sections)
    points = np.asarray(mesh.vertices, np.float64)[:, [0, 2, 1]] * [1.0, -1.0, 1.0]  # z-up to y-up
    points[:, 1] += 0.5
    if top_radius is not None:
        points[:, [0, 2]] *= (1.0 - points[:, 1:2]) + points[:, 1:2] * (top_radius / radius)
    points *= [radius, height, radius]
    return Surface(points + np.asarray(base, np.float64), np.asarray(mesh.faces))  # (x, -z, y): a rotation


def sphere(radius: float, centre: tuple[float, float, float] = (0, 0, 0), subdivisions: int = 3) -> Surface:
    """A smooth icosphere."""
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    return Surface(np.asarray(mesh.vertices, np.float64) + np.asarray(centre, np.float64), np.asarray(mesh.faces))


def dome(radius: float, base: tuple[float, float, float], rings: int = 10, sections: int = 32) -> Surface:
    """A smooth hemisphere sitting on ``base`` (open at the bottom: it sits on a roof)."""
    phi = np.linspace(0.0, np.pi / 2, rings + 1)[:-1]  # from the rim up; the pole is one vertex
    theta = np.arange(sections) * 2 * np.pi / sections
    pp, tt = np.meshgrid(phi, theta, indexing="ij")
    ring_points = np.stack([np.cos(pp) * np.cos(tt), np.sin(pp), np.cos(pp) * np.sin(tt)], -1).reshape(-1, 3)
    points = np.concatenate([ring_points, [[0.0, 1.0, 0.0]]]) * radius + np.asarray(base, np.float64)
    j = np.arange(sections)
    k = (j + 1) % sections
    faces = []
    for i in range(rings - 1):
        a, b = i * sections, (i + 1) * sections
        faces += [np.stack([a + j, b + k, a + k], 1), np.stack([a + j, b + j, b + k], 1)]
    top = (rings - 1) * sections
    faces.append(np.stack([top + j, np.full(sections, len(points) - 1), top + k], 1))
    return Surface(points, np.concatenate(faces))
