"""math3d stays finite and well-formed for the degenerate cases a stage produces."""

from __future__ import annotations

import numpy as np
import pytest

from game.render.math3d import look_at, normal_matrix, perspective, rotate_y, scale, transform_points, translate


def assert_rigid(view: np.ndarray) -> None:
    """Finite, rotation part orthonormal with determinant +1, last row (0, 0, 0, 1)."""
    assert np.isfinite(view).all()
    rotation = view[:3, :3]
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    np.testing.assert_array_equal(view[3], [0, 0, 0, 1])


@pytest.mark.parametrize("eye, target", [
    ((0.0, 6.0, 0.0), (0.0, 0.0, 0.0)),  # a spotlight straight overhead
    ((0.0, -3.0, 0.0), (0.0, 2.0, 0.0)),  # looking straight up
    ((2.0, 5.0, -1.0), (2.0, 5.0 - 1e-9, -1.0)),  # straight down from a tiny distance
    ((0.0, 4.0, 1e-13), (0.0, 0.0, 0.0)),  # almost parallel to up
])
def test_look_at_along_the_up_vector_is_finite_and_orthonormal(eye, target) -> None:
    view = look_at(eye, target)
    assert_rigid(view)
    # the target lies on the view axis, in front of the camera (-z)
    p = transform_points(view, np.array([target]))[0]
    assert abs(p[0]) < 1e-9 and abs(p[1]) < 1e-9 and p[2] < 0
    assert transform_points(view, np.array([eye]))[0] == pytest.approx([0, 0, 0], abs=1e-12)


def test_look_at_keeps_up_when_it_can() -> None:
    view = look_at((0.0, 1.0, 5.0), (0.0, 1.0, 0.0))
    assert_rigid(view)
    np.testing.assert_allclose(view[1, :3], [0, 1, 0], atol=1e-12)  # camera y = world up


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("model", [
    scale(0.0, 1.0, 1.0), scale(1.0, 0.0, 1.0), scale(0.0), scale(1e-30), scale(1e-200), scale(1e30),
    scale(-1.0, 1.0, 1.0), scale(-2.0), translate(1, 2, 3) @ rotate_y(0.7) @ scale(1e-6, 3.0, -0.5),
])
def test_normal_matrix_is_finite_for_degenerate_scales(model) -> None:
    m = normal_matrix(look_at((1, 2, 3), (0, 0, 0)) @ model)
    assert m.shape == (3, 3) and np.isfinite(m).all()
    assert 0 < np.abs(m).max() <= 1.0 + 1e-12  # scaled to unit size: no underflow, no overflow


def test_normal_matrix_directions() -> None:
    # a plane squashed flat along y keeps its +y normal
    n = normal_matrix(scale(1.0, 0.0, 1.0)) @ np.array([0.0, 1.0, 0.0])
    np.testing.assert_allclose(unit(n), [0, 1, 0], atol=1e-12)
    # a mirror in x: the outward normal at (1, 0, 0) lands at (-1, 0, 0) and must point to -x
    n = normal_matrix(scale(-1.0, 1.0, 1.0)) @ np.array([1.0, 0.0, 0.0])
    np.testing.assert_allclose(unit(n), [-1, 0, 0], atol=1e-12)
    # non-uniform scale: normals follow the inverse transpose, not the matrix itself
    n = normal_matrix(scale(2.0, 1.0, 1.0)) @ unit(np.array([1.0, 1.0, 0.0]))
    np.testing.assert_allclose(unit(n), unit(np.array([0.5, 1.0, 0.0])), atol=1e-12)


@pytest.mark.parametrize("near, far", [(0.01, 1e4), (1e-4, 100.0), (1.0, 1e6)])
def test_perspective_with_a_huge_far_near_ratio_is_finite(near, far) -> None:
    proj = perspective(60.0, 16 / 9, near, far)
    assert np.isfinite(proj).all()
    depths = np.geomspace(near, far, 50)
    ndc_z = transform_points(proj, np.stack([np.zeros(50), np.zeros(50), -depths], axis=1))[:, 2]
    assert np.isfinite(ndc_z).all()
    assert ndc_z[0] == pytest.approx(-1.0, abs=1e-9) and ndc_z[-1] == pytest.approx(1.0, abs=1e-6)
    assert (np.diff(ndc_z) > 0).all()  # depth order survives


@pytest.mark.parametrize("args", [(45.0, 1.0, 0.0, 10.0), (45.0, 1.0, 5.0, 5.0), (0.0, 1.0, 0.1, 10.0),
                                  (45.0, 0.0, 0.1, 10.0)])
def test_perspective_refuses_impossible_frusta(args) -> None:
    with pytest.raises(ValueError, match="bad perspective"):
        perspective(*args)
