"""Two-bone IK: reachable targets met exactly, knees bend towards the pole, far targets eased, no NaN."""

from __future__ import annotations

import numpy as np

from game.dancer.ik import SOFT, bone_frame, soft_reach, two_bone

UPPER, LOWER = 0.41, 0.41
HIP = np.array([0.1, 0.9, 0.0])
FORWARD = np.array([0.0, 0.0, 1.0])


def test_reachable_targets_are_met_with_bone_lengths_kept() -> None:
    rng = np.random.default_rng(5)
    targets = HIP + rng.uniform(-0.45, 0.45, (500, 3)) * np.array([1.0, 1.5, 1.0])
    distance = np.linalg.norm(targets - HIP, axis=1)
    keep = (distance < SOFT * (UPPER + LOWER)) & (distance > 0.05)
    knee, end = two_bone(np.broadcast_to(HIP, targets.shape), targets, FORWARD, UPPER, LOWER)
    np.testing.assert_allclose(end[keep], targets[keep], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(knee - HIP, axis=1), UPPER, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(end - knee, axis=1)[keep], LOWER, atol=1e-12)


def test_knee_bends_towards_the_pole_and_never_flips() -> None:
    # sweep the foot from behind to in front of the hip and up: the knee stays in front of the hip-ankle line
    angles = np.linspace(-1.2, 1.2, 400)
    reach = 0.7
    targets = HIP + np.stack([np.zeros_like(angles), -reach * np.cos(angles), reach * np.sin(angles)], -1)
    knee, end = two_bone(np.broadcast_to(HIP, targets.shape), targets, FORWARD, UPPER, LOWER)
    axis = (end - HIP) / np.linalg.norm(end - HIP, axis=1, keepdims=True)
    out = (knee - HIP) - ((knee - HIP) * axis).sum(1, keepdims=True) * axis
    # the bend direction's forward part (pole projected off the chain) stays positive
    pole_perp = FORWARD - (FORWARD * axis).sum(1, keepdims=True) * axis
    assert ((out * pole_perp).sum(1) > 0).all()
    assert np.abs(np.diff(knee, axis=0)).max() < 0.02  # moves smoothly with the target


def test_out_of_reach_targets_are_eased_smoothly() -> None:
    full = UPPER + LOWER
    wanted = np.linspace(0.5, 3.0, 5001)
    spanned = soft_reach(wanted, full)
    assert (spanned <= full).all() and (np.diff(spanned) >= 0).all()
    assert (spanned[wanted < 1.2] < full).all()  # approached, never reached at finite distance
    h, start = 1e-7, SOFT * full  # no kink where the easing starts: the slope is 1 on both sides
    slopes = np.diff(soft_reach(np.array([start - 2 * h, start - h, start + h, start + 2 * h]), full)) / h
    np.testing.assert_allclose(slopes[[0, 2]], 1.0, atol=1e-4)
    np.testing.assert_array_equal(spanned[wanted <= SOFT * full], wanted[wanted <= SOFT * full])
    targets = HIP + np.outer(wanted, [0.0, -1.0, 0.2]) / np.hypot(1.0, 0.2)
    knee, end = two_bone(np.broadcast_to(HIP, targets.shape), targets, FORWARD, UPPER, LOWER)
    assert np.isfinite(knee).all() and np.abs(np.diff(end, axis=0)).max() < 1e-3


def test_degenerate_inputs_give_no_nan() -> None:
    pole_along_chain = np.array([0.0, -1.0, 0.0])
    for target, pole in ((HIP, FORWARD), (HIP + [0.0, -0.5, 0.0], pole_along_chain), (HIP + 1e-15, FORWARD)):
        knee, end = two_bone(HIP, target, pole, UPPER, LOWER)
        assert np.isfinite(knee).all() and np.isfinite(end).all()
        np.testing.assert_allclose(np.linalg.norm(knee - HIP), UPPER, atol=1e-9)


def test_bone_frames_are_rotations_along_the_bone() -> None:
    rng = np.random.default_rng(2)
    start, end = rng.normal(size=(100, 3)), rng.normal(size=(100, 3))
    frame = bone_frame(start, end, FORWARD, np.array([0.0, -1.0, 0.0]))
    np.testing.assert_allclose(frame @ np.swapaxes(frame, 1, 2), np.broadcast_to(np.eye(3), frame.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(frame), 1.0, atol=1e-12)
    along = (end - start) / np.linalg.norm(end - start, axis=1, keepdims=True)
    np.testing.assert_allclose(frame @ np.array([0.0, -1.0, 0.0]), along, atol=1e-12)
