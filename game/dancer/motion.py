"""GL-free dancer motion: ``pose(t)`` is a pure function of song time, batched over times in float64.

From the step plan come the feet: planted on their spot, or swinging between two plants on a lift arc
(minimum-jerk across the floor, a sine up and down, toes pointed in the air), touching down exactly at the
plant's time. The pelvis rides over the feet, shifting its weight onto the standing foot during a swing,
dips on the beat (a light bounce that never stops, also between notes), turns a little with the feet;
arms swing in counter phase to the legs and pump with the bounce. Legs follow by two-bone IK, and the
pelvis is kept low enough that a planted foot is always within reach. Every time is taken relative to the
plants around it, so a 10-hour song time is as smooth as the first second.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from game.chart.notes import PANELS
from game.dancer.ik import SOFT, bone_frame, two_bone
from game.dancer.layout import GROUND, SOLE_FORWARD
from game.dancer.planner import FootPlan, StepPlan, plan_steps
from game.dancer.skeleton import (
    ANKLE_HEIGHT,
    JOINTS,
    REST_OFFSET,
    SHIN,
    THIGH,
    Skeleton,
    forward_kinematics,
    joint_index,
)

if TYPE_CHECKING:
    from game.chart.song import Chart

__all__ = ["Feet", "DancerMotion", "PoseCache"]

PELVIS_HEIGHT = 0.925  # standing height of the pelvis joint, knees a little soft
BOB = 0.028  # depth of the dip on the beat, m
SWAY = 0.012  # side sway over two bounces, m
FOOT_YAW = 0.14  # toes out, rad
REACH = SOFT * (THIGH + SHIN) * 0.995  # a planted foot's ankle stays within this of its hip
_J = {name: joint_index(name) for name in JOINTS}


def _rotation(a: np.ndarray, i: int, j: int) -> np.ndarray:
    """Rotations (…, 3, 3) by angles ``a`` in the plane of axes i -> j (x: 1, 2; y: 2, 0; z: 0, 1)."""
    a = np.asarray(a, np.float64)
    m = np.zeros((*a.shape, 3, 3))
    c, s = np.cos(a), np.sin(a)
    k = 3 - i - j
    m[..., k, k] = 1.0
    m[..., i, i] = m[..., j, j] = c
    m[..., j, i], m[..., i, j] = s, -s
    return m


def _rot_x(a: np.ndarray) -> np.ndarray:
    return _rotation(a, 1, 2)


def _rot_y(a: np.ndarray) -> np.ndarray:
    return _rotation(a, 2, 0)


def _rot_z(a: np.ndarray) -> np.ndarray:
    return _rotation(a, 0, 1)


def _smooth_min(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """min(a, b) with its corner rounded over a width ``k`` (never above the true minimum)."""
    h = np.maximum(k - np.abs(a - b), 0.0) / k
    return np.minimum(a, b) - h * h * k / 4.0


def _plant_at(plan: FootPlan, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """(index of the last plant touching down by ``t``, clamped to the plan; whether the foot is still down)."""
    k = np.clip(np.searchsorted(plan.down, t, side="right") - 1, 0, len(plan.down) - 1)
    return k, t < plan.up[k]


@dataclass(frozen=True)
class Feet:
    """Both feet at a batch of times: arrays (N, 2, …), foot 0 left, 1 right (dancer frame)."""

    sole: np.ndarray  # (N, 2, 3) the sole centre; y = GROUND when planted
    rotation: np.ndarray  # (N, 2, 3, 3) the foot's world rotation
    swing: np.ndarray  # (N, 2) swing phase 0..1, 0 while planted
    reach: np.ndarray  # (N, 2) 0..1: how much a swing may move the body (short, fast swings less)
    planted: np.ndarray  # (N, 2) bool
    panel: np.ndarray  # (N, 2) the panel the foot stands on (-1 home/none, or swinging)


class DancerMotion:
    """The dancer's motion for one chart: a step plan plus the chart's timing (for the beat)."""

    def __init__(self, plan: StepPlan, timing: object | None = None) -> None:
        self.plan = plan
        self.timing = timing  # a TimingMap; None keeps a steady 120 BPM bounce

    @classmethod
    def from_chart(cls, chart: Chart) -> DancerMotion:
        """Plan the chart's steps and move to its timing."""
        return cls(plan_steps(chart.notes), chart.timing)

    # ---- feet --------------------------------------------------------------------------------------------

    def feet(self, times: np.ndarray | float) -> Feet:
        """Both feet at each song time (float64 seconds)."""
        t = np.atleast_1d(np.asarray(times, np.float64))
        parts = [self._foot(f, t) for f in (0, 1)]
        return Feet(*(np.stack([p[i] for p in parts], axis=1) for i in range(6)))

    def _foot(self, f: int, t: np.ndarray) -> tuple[np.ndarray, ...]:
        plan = self.plan.feet[f]
        k, planted = _plant_at(plan, t)
        nxt = np.minimum(k + 1, len(plan.down) - 1)
        duration = np.maximum(plan.down[nxt] - plan.up[k], 1e-6)
        s = np.where(planted, 0.0, np.clip((t - plan.up[k]) / duration, 0.0, 1.0))
        start, end = plan.xz[k], plan.xz[nxt]
        distance = np.linalg.norm(end - start, axis=-1)
        ease = s * s * s * (10.0 + s * (-15.0 + 6.0 * s))  # minimum jerk
        xz = start + (end - start) * ease[:, None]
        quick = np.minimum(duration / 0.25, 1.0)
        arc = np.sin(np.pi * s)
        height = np.clip(0.05 + 0.25 * distance, 0.05, 0.14) * quick * arc
        sole = np.stack([xz[:, 0], GROUND + height, xz[:, 1]], axis=-1)
        side = 1.0 if f == 0 else -1.0
        rotation = _rot_y(np.full(t.shape, side * FOOT_YAW)) @ _rot_x(0.25 * quick * arc)
        reach = np.where(planted, 0.0, np.minimum(duration / 0.3, 1.0))
        panel = np.where(planted, plan.panel[k], -1)
        return sole, rotation, s, reach, planted, panel

    def pressed_panels(self, t: float, feet: Feet | None = None) -> tuple[bool, bool, bool, bool]:
        """Which of the four panels a foot of the dancer stands on at song time ``t`` (``feet``: ``feet(t)``
        when already at hand; without it only the plans are searched)."""
        panels = feet.panel[0] if feet is not None else [self._standing_panel(f, t) for f in (0, 1)]
        return tuple(any(panel == p for panel in panels) for p in range(PANELS))  # type: ignore[return-value]

    def _standing_panel(self, f: int, t: float) -> int:
        """The panel foot ``f`` is planted on at time ``t``, -1 while it swings or stands at home (as ``_foot``)."""
        plan = self.plan.feet[f]
        k, planted = _plant_at(plan, t)
        return int(plan.panel[k]) if planted else -1

    # ---- beat --------------------------------------------------------------------------------------------

    def bounce_phase(self, t: np.ndarray) -> np.ndarray:
        """0..1 phase of the bounce: once per beat, halved or doubled so one bounce lasts about 0.5 s."""
        if self.timing is None:
            beat, bpm = t * 2.0, np.full(t.shape, 120.0)
        else:
            beat = np.asarray(self.timing.beat_at(t), np.float64)
            bpm = np.abs(np.asarray(self.timing.bpm_at(beat), np.float64))
        per = np.exp2(np.round(np.log2(np.clip(bpm, 1e-6, 1e9) / 120.0)))
        return np.mod(beat / per, 2.0)

    # ---- whole body --------------------------------------------------------------------------------------

    def pose_batch(self, times: np.ndarray | float) -> Skeleton:
        """The skeleton at each song time: world matrices (N, J, 4, 4) in the dancer frame."""
        t = np.atleast_1d(np.asarray(times, np.float64))
        n = t.shape[0]
        feet = self.feet(t)
        phase = self.bounce_phase(t)
        dip = 0.5 + 0.5 * np.cos(2.0 * np.pi * phase)  # 1 on the beat
        # weight shift: a swinging foot gives its weight to the standing one (less for quick swings)
        weight = 1.0 - 0.85 * np.sin(np.pi * feet.swing) * feet.reach
        centre = (feet.sole[..., [0, 2]] * weight[..., None]).sum(axis=1) / weight.sum(axis=1)[:, None]
        across = feet.sole[:, 1, [0, 2]] - feet.sole[:, 0, [0, 2]]
        yaw = 0.4 * np.clip(np.arctan2(across[:, 1], -across[:, 0]), -1.0, 1.0)
        pelvis_rot = _rot_y(yaw) @ _rot_x(np.full(n, 0.05))
        sway = SWAY * np.sin(np.pi * phase)
        pelvis_xz = centre + np.stack([sway, np.full(n, -0.02)], axis=-1)
        # the pelvis dips on the beat, but never so high that a foot leaves its hip's reach
        height = np.full(n, PELVIS_HEIGHT) - BOB * dip
        ankles = feet.sole - (feet.rotation @ np.array([0.0, -ANKLE_HEIGHT, SOLE_FORWARD]))
        hips_off = np.stack([pelvis_rot @ REST_OFFSET[_J[h]] for h in ("l_hip", "r_hip")], axis=1)
        for f in (0, 1):
            flat = np.hypot(pelvis_xz[:, 0] + hips_off[:, f, 0] - ankles[:, f, 0],
                            pelvis_xz[:, 1] + hips_off[:, f, 2] - ankles[:, f, 2])
            top = ankles[:, f, 1] - hips_off[:, f, 1] + np.sqrt(np.maximum(REACH * REACH - flat * flat, 0.0))
            height = _smooth_min(height, top, 0.04)
        root = np.stack([pelvis_xz[:, 0], height, pelvis_xz[:, 1]], axis=-1)
        local = np.broadcast_to(np.eye(3), (n, len(JOINTS), 3, 3)).copy()
        local[:, _J["pelvis"]] = pelvis_rot
        local[:, _J["spine"]] = _rot_x(0.04 + 0.06 * dip)
        local[:, _J["chest"]] = _rot_y(-0.5 * yaw) @ _rot_z(-2.0 * sway)
        local[:, _J["head"]] = _rot_y(-0.3 * yaw) @ _rot_x(-0.12 - 0.04 * dip)
        self._arms(local, feet, dip)
        self._legs(local, root, pelvis_rot, hips_off, ankles, feet)
        return forward_kinematics(root, local)

    @staticmethod
    def _arms(local: np.ndarray, feet: Feet, dip: np.ndarray) -> None:
        """Counter-phase swing: each arm goes forward with the opposite foot, elbows pump on the beat."""
        forward = feet.sole[:, :, 2]
        lift = np.sin(np.pi * feet.swing) * feet.reach
        for f, (shoulder, elbow) in enumerate((("l_shoulder", "l_elbow"), ("r_shoulder", "r_elbow"))):
            other = 1 - f
            swing = -1.4 * (forward[:, other] - forward[:, f]) - 0.35 * lift[:, other] + 0.1 * lift[:, f]
            side = 1.0 if f == 0 else -1.0
            local[:, _J[shoulder]] = _rot_z(np.full(dip.shape, side * 0.22)) @ _rot_x(np.clip(swing, -0.9, 0.7))
            local[:, _J[elbow]] = _rot_x(-(0.75 + 0.35 * dip + 0.3 * lift[:, other]))

    @staticmethod
    def _legs(local: np.ndarray, root: np.ndarray, pelvis_rot: np.ndarray, hips_off: np.ndarray,
              ankles: np.ndarray, feet: Feet) -> None:
        """Two-bone IK from each hip to its ankle target, knees over the toes; the foot keeps its angle."""
        body_forward = pelvis_rot[:, :, 2]
        rest_axis = np.array([0.0, -1.0, 0.0])
        for f, (hip, knee, ankle) in enumerate((("l_hip", "l_knee", "l_ankle"), ("r_hip", "r_knee", "r_ankle"))):
            hip_pos = root + hips_off[:, f]
            toes = feet.rotation[:, f, :, 2]
            outward = pelvis_rot[:, :, 0] * (0.15 if f == 0 else -0.15)
            pole = 0.6 * toes + 0.4 * body_forward + outward
            knee_pos, ankle_pos = two_bone(hip_pos, ankles[:, f], pole, THIGH, SHIN)
            thigh = bone_frame(hip_pos, knee_pos, pole, rest_axis)
            shin = bone_frame(knee_pos, ankle_pos, pole, rest_axis)
            local[:, _J[hip]] = np.swapaxes(pelvis_rot, -1, -2) @ thigh
            local[:, _J[knee]] = np.swapaxes(thigh, -1, -2) @ shin
            local[:, _J[ankle]] = np.swapaxes(shin, -1, -2) @ feet.rotation[:, f]

    def pose(self, t: float) -> Skeleton:
        """The skeleton at one song time: world matrices (J, 4, 4)."""
        return Skeleton(self.pose_batch(t).world[0])


class PoseCache:
    """``pose(t)`` of a DancerMotion for a frame loop: poses computed in batches on a fixed time grid and
    blended linearly between the two grid samples around ``t``.

    One batched call (``BLOCK`` samples, ~0.13 s of song) costs a few single poses, so a frame pays a blend
    of two (J, 4, 4) arrays most of the time (~0.15 against ~0.75 ms here). At ``GRID_HZ`` the blend is
    within ~2e-6 m of the exact pose (median) and 1 mm at worst, in the grid step where a foot lifts off (its
    upward speed starts there at once); the grid is absolute, so the result is still a pure function of ``t``.
    """

    GRID_HZ = 480.0
    BLOCK = 64

    def __init__(self, motion: DancerMotion) -> None:
        self.motion = motion
        self._first = 0  # grid index of the cached block's first sample
        self._world: np.ndarray | None = None  # (BLOCK + 1, J, 4, 4)

    def pose(self, t: float) -> Skeleton:
        """The skeleton at song time ``t`` (world (J, 4, 4))."""
        x = float(t) * self.GRID_HZ
        i = int(np.floor(x))
        if self._world is None or not self._first <= i < self._first + self.BLOCK:
            self._first = i
            self._world = self.motion.pose_batch((i + np.arange(self.BLOCK + 1)) / self.GRID_HZ).world
        j, w = i - self._first, x - i
        return Skeleton(self._world[j] * (1.0 - w) + self._world[j + 1] * w)
