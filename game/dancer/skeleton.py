"""GL-free skeleton: 19 joints with a 1.75 m human rest pose and batched forward kinematics (float64).

Dancer frame (see layout.py): y up, facing +z, left is +x. Each joint's rest offset is given in its
parent's frame (all rest rotations are identity); a pose is the root's translation plus one local
rotation per joint. ``forward_kinematics`` turns poses into world matrices for every joint, batched over
any leading axes so the report can evaluate thousands of song times at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["JOINTS", "PARENT", "REST_OFFSET", "BONE_END", "Skeleton", "forward_kinematics", "joint_index"]

# name, parent name, rest offset from the parent (m)
_TABLE: tuple[tuple[str, str | None, tuple[float, float, float]], ...] = (
    ("pelvis", None, (0.0, 0.95, 0.0)),
    ("spine", "pelvis", (0.0, 0.10, -0.01)),
    ("chest", "spine", (0.0, 0.22, 0.0)),
    ("neck", "chest", (0.0, 0.20, 0.01)),
    ("head", "neck", (0.0, 0.09, 0.01)),
    ("l_shoulder", "chest", (0.185, 0.15, -0.01)),
    ("l_elbow", "l_shoulder", (0.0, -0.29, 0.0)),
    ("l_hand", "l_elbow", (0.0, -0.255, 0.0)),
    ("r_shoulder", "chest", (-0.185, 0.15, -0.01)),
    ("r_elbow", "r_shoulder", (0.0, -0.29, 0.0)),
    ("r_hand", "r_elbow", (0.0, -0.255, 0.0)),
    ("l_hip", "pelvis", (0.09, -0.05, 0.0)),
    ("l_knee", "l_hip", (0.0, -0.41, 0.0)),
    ("l_ankle", "l_knee", (0.0, -0.41, 0.0)),
    ("l_toe", "l_ankle", (0.0, -0.06, 0.13)),
    ("r_hip", "pelvis", (-0.09, -0.05, 0.0)),
    ("r_knee", "r_hip", (0.0, -0.41, 0.0)),
    ("r_ankle", "r_knee", (0.0, -0.41, 0.0)),
    ("r_toe", "r_ankle", (0.0, -0.06, 0.13)),
)
JOINTS: tuple[str, ...] = tuple(name for name, _, _ in _TABLE)
PARENT: tuple[int, ...] = tuple(-1 if p is None else JOINTS.index(p) for _, p, _ in _TABLE)
REST_OFFSET = np.array([offset for _, _, offset in _TABLE], np.float64)
# each joint's bone runs from the joint to this child's rest offset (the first child), None for leaves
BONE_END: tuple[int | None, ...] = tuple(next((c for c, p in enumerate(PARENT) if p == j), None)
                                         for j in range(len(JOINTS)))
ANKLE_HEIGHT = 0.08  # the ankle's height above the sole when the foot is flat
THIGH, SHIN = 0.41, 0.41
UPPER_ARM, FOREARM = 0.29, 0.255


def joint_index(name: str) -> int:
    """The index of joint ``name`` (KeyError naming it when unknown)."""
    try:
        return JOINTS.index(name)
    except ValueError:
        raise KeyError(f"no joint named {name!r}") from None


@dataclass(frozen=True)
class Skeleton:
    """World matrices of every joint for a batch of poses: ``world`` is (…, J, 4, 4) float64."""

    world: np.ndarray

    def position(self, name: str) -> np.ndarray:
        """World position(s) (…, 3) of joint ``name``."""
        return self.world[..., joint_index(name), :3, 3]

    def rotation(self, name: str) -> np.ndarray:
        """World rotation(s) (…, 3, 3) of joint ``name``."""
        return self.world[..., joint_index(name), :3, :3]


def forward_kinematics(root: np.ndarray, local: np.ndarray) -> Skeleton:
    """World matrices from the root translation (…, 3) and local rotations (…, J, 3, 3).

    A joint's world matrix is its parent's world matrix times the rest offset's translation times its
    local rotation; the root's translation replaces its rest offset.
    """
    root = np.asarray(root, np.float64)
    local = np.asarray(local, np.float64)
    shape = local.shape[:-3]
    world = np.zeros((*shape, len(JOINTS), 4, 4))
    world[..., 3, 3] = 1.0
    for j, parent in enumerate(PARENT):
        if parent < 0:
            world[..., j, :3, :3] = local[..., j, :, :]
            world[..., j, :3, 3] = root
            continue
        p_rot = world[..., parent, :3, :3]
        world[..., j, :3, :3] = p_rot @ local[..., j, :, :]
        world[..., j, :3, 3] = world[..., parent, :3, 3] + p_rot @ REST_OFFSET[j]
    return Skeleton(world)
