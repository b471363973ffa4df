"""3D transform math in float64 numpy (uploaded to GL as float32).

Matrices are 4x4, column-vector convention (``p' = M @ p``), right-handed, OpenGL
clip space (z in [-1, 1]). Every function stays finite for degenerate input: a
look-at along the up vector, a zero or tiny scale, a zero-length vector.
"""

from __future__ import annotations

import math

import numpy as np

EPS = 1e-12


def normalize(v: np.ndarray, fallback: np.ndarray | None = None) -> np.ndarray:
    """``v / |v|``, or ``fallback`` (default +z) when ``v`` is (near) zero or not finite."""
    v = np.asarray(v, dtype=np.float64)
    n = float(np.linalg.norm(v))
    if not math.isfinite(n) or n < EPS:
        return np.array([0.0, 0.0, 1.0]) if fallback is None else np.asarray(fallback, np.float64)
    return v / n


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """A perspective projection; ``near`` and ``far`` are positive distances, ``far > near``."""
    if not (near > 0 and far > near and aspect > 0 and 0 < fov_y_deg < 180):
        raise ValueError(f"bad perspective: fov {fov_y_deg}, aspect {aspect}, near {near}, far {far}")
    f = 1.0 / math.tan(math.radians(fov_y_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(left: float, right: float, bottom: float, top: float, near: float, far: float) -> np.ndarray:
    """An orthographic projection of the given box."""
    m = np.eye(4)
    m[0, 0] = 2.0 / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[2, 2] = -2.0 / (far - near)
    m[:3, 3] = (-(right + left) / (right - left), -(top + bottom) / (top - bottom), -(far + near) / (far - near))
    return m


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` of two 3-vectors, written out (np.cross costs ~10 us a call at this size; views run per frame)."""
    (a0, a1, a2), (b0, b1, b2) = np.asarray(a, np.float64).tolist(), np.asarray(b, np.float64).tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def orthonormal_basis(forward: np.ndarray, up_hint: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Right, up, forward axes for a view along ``forward``.

    When ``forward`` is (anti)parallel to ``up_hint`` (a light straight overhead) the
    hint is replaced by the world axis least aligned with ``forward``, so the basis
    stays orthonormal instead of collapsing to NaN.
    """
    f = normalize(forward, np.array([0.0, 0.0, -1.0]))
    up = normalize(up_hint, np.array([0.0, 1.0, 0.0]))
    right = cross3(f, up)
    if np.linalg.norm(right) < 1e-6:
        axis = np.zeros(3)
        axis[int(np.argmin(np.abs(f)))] = 1.0
        right = cross3(f, axis)
    right = normalize(right)
    return right, cross3(right, f), f


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray = (0.0, 1.0, 0.0)) -> np.ndarray:
    """The view matrix of a camera at ``eye`` looking at ``target``."""
    eye = np.asarray(eye, np.float64)
    right, true_up, f = orthonormal_basis(np.asarray(target, np.float64) - eye, np.asarray(up, np.float64))
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = right, true_up, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def normal_matrix(model_view: np.ndarray) -> np.ndarray:
    """The 3x3 matrix that takes normals to eye space: inverse-transpose of the upper 3x3.

    A singular matrix (zero scale on an axis) has no inverse; the cofactor matrix is
    the inverse-transpose up to a positive factor and stays defined, and shaders
    normalise normals anyway. The result is scaled to unit size so tiny scales do not
    underflow.
    """
    # rows: cross(a1, a2), cross(a2, a0), cross(a0, a1), written out (np.cross costs ~40 us a call, and this
    # runs for every item every frame)
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = np.asarray(model_view, np.float64)[:3, :3].tolist()
    cof = np.array([[a11 * a22 - a12 * a21, a12 * a20 - a10 * a22, a10 * a21 - a11 * a20],
                    [a21 * a02 - a22 * a01, a22 * a00 - a20 * a02, a20 * a01 - a21 * a00],
                    [a01 * a12 - a02 * a11, a02 * a10 - a00 * a12, a00 * a11 - a01 * a10]])
    # cofactor(A) = det(A) * inv(A).T; flip the sign for mirrored transforms so normals still face out.
    det = a00 * cof[0, 0] + a01 * cof[0, 1] + a02 * cof[0, 2]
    if det < 0:
        cof = -cof
    scale = float(np.abs(cof).max())
    if not math.isfinite(scale) or scale < 1e-300:
        return np.eye(3)
    return cof / scale


def translate(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def scale(sx: float, sy: float | None = None, sz: float | None = None) -> np.ndarray:
    sy = sx if sy is None else sy
    sz = sx if sz is None else sz
    return np.diag([sx, sy, sz, 1.0])


def rotate_y(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    m = np.eye(4)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, s, -s, c
    return m


def transform_points(m: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 4x4 transform to (N, 3) points, with the perspective divide."""
    p = np.asarray(points, np.float64)
    h = p @ m[:3, :3].T + m[:3, 3]
    w = p @ m[3, :3] + m[3, 3]
    return h / np.where(np.abs(w) < EPS, EPS, w)[:, None]

