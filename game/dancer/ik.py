"""GL-free analytic two-bone inverse kinematics (legs and arms), batched over leading axes in float64.

``two_bone`` places the middle joint (knee, elbow) by the law of cosines in the plane of the root, the
target and a pole vector (knees bend forward, elbows back), so the bend direction never flips. Targets
beyond ``SOFT`` of the chain's reach are pulled in along a smooth exponential curve, and targets closer
than the bones allow are pushed out, so an unreachable target never makes the chain snap or go NaN.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SOFT", "soft_reach", "two_bone", "bone_frame", "cross"]

SOFT = 0.97  # beyond this fraction of full reach the reach is eased, never quite reaching straight


def soft_reach(distance: np.ndarray, reach: float) -> np.ndarray:
    """The distance the chain actually spans for a wanted ``distance``: equal up to ``SOFT * reach``,
    then easing towards (never reaching) ``reach``, with a continuous first derivative."""
    d = np.asarray(distance, np.float64)
    start = SOFT * reach
    room = reach - start
    eased = start + room * (1.0 - np.exp(-(d - start) / room))
    return np.where(d > start, eased, d)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (broadcasting); much cheaper than ``np.cross`` on small batches."""
    a, b = np.broadcast_arrays(np.asarray(a, np.float64), np.asarray(b, np.float64))
    out = np.empty(a.shape)
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _unit(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(n > 1e-9, v / np.maximum(n, 1e-12), fallback)


def two_bone(root: np.ndarray, target: np.ndarray, pole: np.ndarray, upper: float,
             lower: float) -> tuple[np.ndarray, np.ndarray]:
    """(middle joint, end) positions (…, 3) for a chain of bone lengths ``upper``, ``lower`` from ``root``
    towards ``target``, bending towards ``pole`` (a direction). ``end`` equals ``target`` when reachable."""
    root, target, pole = (np.asarray(a, np.float64) for a in (root, target, pole))
    offset = target - root
    wanted = np.linalg.norm(offset, axis=-1)
    axis = _unit(offset, np.array([0.0, -1.0, 0.0]))
    shortest = abs(upper - lower) + 1e-4
    d = np.maximum(soft_reach(wanted, upper + lower), shortest)
    along = (upper * upper - lower * lower + d * d) / (2.0 * d)
    height = np.sqrt(np.maximum(upper * upper - along * along, 0.0))
    bend = pole - (pole * axis).sum(axis=-1, keepdims=True) * axis
    # a pole parallel to the chain gives no plane: fall back to any direction perpendicular to it
    spare = cross(axis, np.array([1.0, 0.0, 0.0]))
    spare = _unit(spare, cross(axis, np.array([0.0, 0.0, 1.0])))
    bend = _unit(bend, spare)
    middle = root + axis * along[..., None] + bend * height[..., None]
    return middle, root + axis * d[..., None]


def bone_frame(start: np.ndarray, end: np.ndarray, forward: np.ndarray, rest_axis: np.ndarray) -> np.ndarray:
    """World rotations (…, 3, 3) of bones running ``start`` to ``end``, whose rest direction is
    ``rest_axis`` (local unit vector, ±y), with their local +z turned as close to ``forward`` as allowed."""
    along = _unit(np.asarray(end, np.float64) - start, np.array([0.0, -1.0, 0.0]))
    y = along * float(rest_axis[1])  # the bone's local +y in world space
    fwd = np.asarray(forward, np.float64)
    z = fwd - (fwd * y).sum(axis=-1, keepdims=True) * y
    z = _unit(z, _unit(cross(np.array([1.0, 0.0, 0.0]), y), np.array([0.0, 0.0, 1.0])))
    x = cross(y, z)
    return np.stack([x, y, z], axis=-1)
