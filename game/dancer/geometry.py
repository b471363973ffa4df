"""GL-free geometry of the dancer and its mat, built by our own code as numpy arrays.

Body parts are surfaces of revolution (a radius profile turned about the bone's axis, with elliptical
cross-sections for the torso and hips) and ellipsoids with smooth analytic normals; the mat is flat-shaded
boxes and arrow plates. Every part is given in its joint's frame, so the figure draws each with the
joint's world matrix. A part is ``(positions (N, 3), normals (N, 3), indices (M, 3))``, all float64/int.
"""

from __future__ import annotations

import numpy as np

from game.dancer.layout import MAT_HEIGHT, MAT_SIZE, PANEL_SIZE, PANEL_XZ
from game.dancer.skeleton import ANKLE_HEIGHT, REST_OFFSET, joint_index

__all__ = ["Part", "body_parts", "mat_parts", "lathe", "ellipsoid", "box"]

Part = tuple[np.ndarray, np.ndarray, np.ndarray]
SEGMENTS = 16  # around the axis


def _grid_indices(rings: int, around: int) -> np.ndarray:
    """Triangles joining ``rings`` rings of ``around + 1`` vertices (the seam duplicated)."""
    r, a = np.meshgrid(np.arange(rings - 1), np.arange(around), indexing="ij")
    v0 = r * (around + 1) + a
    v1, v2, v3 = v0 + 1, v0 + around + 1, v0 + around + 2
    return np.concatenate([np.stack([v0, v2, v1], -1), np.stack([v1, v2, v3], -1)]).reshape(-1, 3)


def lathe(radius: np.ndarray, height: np.ndarray, squash: tuple[float, float] = (1.0, 1.0)) -> Part:
    """Turn the profile (``radius``, ``height``) (bottom pole to top pole) about +y; ``squash`` scales the
    cross-section's x and z (an ellipse)."""
    radius, height = np.asarray(radius, np.float64), np.asarray(height, np.float64)
    dr, dy = np.gradient(radius), np.gradient(height)
    n_r, n_y = dy, -dr  # outward in the profile plane
    length = np.hypot(n_r, n_y)
    n_r, n_y = n_r / length, n_y / length
    n_r[[0, -1]], n_y[[0, -1]] = 0.0, (-1.0, 1.0)  # exact pole normals: a closed, smooth hull
    phi = np.linspace(0.0, 2.0 * np.pi, SEGMENTS + 1)
    c, s = np.cos(phi)[None], np.sin(phi)[None]
    sx, sz = squash
    positions = np.stack([radius[:, None] * c * sx, np.repeat(height[:, None], len(phi), 1),
                          radius[:, None] * s * sz], -1).reshape(-1, 3)
    normals = np.stack([n_r[:, None] * c / sx, np.repeat(n_y[:, None], len(phi), 1), n_r[:, None] * s / sz], -1)
    normals = normals.reshape(-1, 3)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return positions, normals, _grid_indices(len(radius), SEGMENTS)


def capsule(length: float, r0: float, r1: float, squash: tuple[float, float] = (1.0, 1.0), rings: int = 6) -> Part:
    """A tapered capsule along +y from 0 to ``length``: radius ``r0`` at the start, ``r1`` at the end."""
    a = np.linspace(-np.pi / 2, 0.0, rings)
    b = np.linspace(0.0, np.pi / 2, rings)
    radius = np.concatenate([r0 * np.cos(a), r1 * np.cos(b[1:])])
    height = np.concatenate([r0 * np.sin(a), length + r1 * np.sin(b[1:])])
    return lathe(radius, height, squash)


def ellipsoid(radii: tuple[float, float, float], center: tuple[float, float, float] = (0.0, 0.0, 0.0),
              rings: int = 11) -> Part:
    """An ellipsoid with semi-axes ``radii`` about ``center``."""
    a = np.linspace(-np.pi / 2, np.pi / 2, rings)
    rx, ry, rz = radii
    positions, normals, indices = lathe(np.cos(a), np.sin(a))
    normals = normals / np.array([rx, ry, rz])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return positions * np.array(radii) + np.array(center), normals, indices


def box(size: tuple[float, float, float], center: tuple[float, float, float]) -> Part:
    """An axis-aligned box, each face with its own vertices (flat normals)."""
    half = np.array(size) / 2.0
    positions, normals, indices = [], [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = sign
            u, v = np.eye(3)[(axis + 1) % 3], np.eye(3)[(axis + 2) % 3]
            if sign < 0:
                u, v = v, u
            base = len(positions)
            for du, dv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                positions.append(np.array(center) + half * (n + du * u + dv * v))
                normals.append(n)
            indices += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    return np.array(positions), np.array(normals), np.array(indices)


def transformed(part: Part, matrix: np.ndarray) -> Part:
    """``part`` moved by a rigid 4x4 ``matrix``."""
    positions, normals, indices = part
    rot = matrix[:3, :3]
    return positions @ rot.T + matrix[:3, 3], normals @ rot.T, indices


def _along(direction: np.ndarray) -> np.ndarray:
    """A rotation taking +y to ``direction`` (z kept as close to +z as possible)."""
    y = direction / np.linalg.norm(direction)
    z = np.array([0.0, 0.0, 1.0]) - y[2] * y
    z = z / np.linalg.norm(z) if np.linalg.norm(z) > 1e-6 else np.array([1.0, 0.0, 0.0])
    m = np.eye(4)
    m[:3, :3] = np.stack([np.cross(y, z), y, z], -1)
    return m


def _limb(child: str, r0: float, r1: float) -> Part:
    """A capsule from a joint to its child's rest position."""
    offset = REST_OFFSET[joint_index(child)]
    return transformed(capsule(float(np.linalg.norm(offset)), r0, r1), _along(offset))


def body_parts() -> list[tuple[str, str, Part]]:
    """(joint, material name, part) for every piece of the figure, in the joints' frames."""
    sole = -ANKLE_HEIGHT
    parts: list[tuple[str, str, Part]] = [
        ("pelvis", "pants", ellipsoid((0.155, 0.10, 0.105), (0.0, -0.02, 0.0))),
        ("spine", "shirt", capsule(0.2, 0.125, 0.14, (1.0, 0.72))),
        ("chest", "shirt", transformed(capsule(0.12, 0.15, 0.13, (1.15, 0.68)), _offset(0.0, 0.03, 0.0))),
        ("neck", "skin", capsule(0.09, 0.048, 0.045)),
        ("head", "skin", ellipsoid((0.092, 0.112, 0.102), (0.0, 0.08, 0.012))),
        ("head", "hair", ellipsoid((0.097, 0.085, 0.1), (0.0, 0.125, -0.012))),
        ("head", "visor", ellipsoid((0.075, 0.022, 0.04), (0.0, 0.095, 0.082))),
    ]
    for side in ("l", "r"):
        parts += [
            (f"{side}_shoulder", "shirt", _limb(f"{side}_elbow", 0.056, 0.045)),
            (f"{side}_elbow", "skin", _limb(f"{side}_hand", 0.043, 0.032)),
            (f"{side}_hand", "skin", ellipsoid((0.03, 0.075, 0.048), (0.0, -0.065, 0.008))),
            (f"{side}_hip", "pants", _limb(f"{side}_knee", 0.082, 0.056)),
            (f"{side}_knee", "pants", _limb(f"{side}_ankle", 0.054, 0.042)),
            # the shoe: its flat bottom is the sole, ANKLE_HEIGHT below the ankle, heel to toe
            (f"{side}_ankle", "shoe", ellipsoid((0.05, 0.045, 0.125), (0.0, sole + 0.045, 0.045))),
        ]
    return parts


def _offset(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _arrow(panel: int, y: float) -> Part:
    """A flat arrow plate pointing away from the mat's centre over ``panel``, its top at ``y``."""
    outline = np.array([[0.0, 0.1], [0.085, 0.0], [0.035, 0.0], [0.035, -0.09], [-0.035, -0.09],
                        [-0.035, 0.0], [-0.085, 0.0]])  # (across, out) arrow pointing +out
    out = PANEL_XZ[panel] / np.linalg.norm(PANEL_XZ[panel])
    across = np.array([out[1], -out[0]])
    xz = PANEL_XZ[panel] + outline[:, :1] * across + outline[:, 1:] * out
    positions = np.column_stack([xz[:, 0], np.full(len(xz), y), xz[:, 1]])
    tris = np.array([[0, 1, 6], [2, 3, 4], [2, 4, 5]])
    tris = np.where(np.cross(positions[tris[:, 1]] - positions[tris[:, 0]],
                             positions[tris[:, 2]] - positions[tris[:, 0]])[:, 1:2] < 0, tris[:, ::-1], tris)
    return positions, np.tile([0.0, 1.0, 0.0], (len(xz), 1)), tris


def mat_parts() -> list[tuple[str, Part]]:
    """(name, part) of the mat in the dancer frame: base, centre, four panels (``panel0``..) and arrows."""
    top = MAT_HEIGHT
    parts = [("base", box((MAT_SIZE, top * 0.6, MAT_SIZE), (0.0, top * 0.3, 0.0))),
             ("centre", box((PANEL_SIZE, top * 0.4, PANEL_SIZE), (0.0, top * 0.8, 0.0)))]
    for p in range(len(PANEL_XZ)):
        x, z = PANEL_XZ[p]
        parts.append((f"panel{p}", box((PANEL_SIZE, top * 0.4, PANEL_SIZE), (x, top * 0.8, z))))
    for p in range(len(PANEL_XZ)):
        parts.append((f"arrow{p}", _arrow(p, top + 0.001)))
    return parts
