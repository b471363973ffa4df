"""Phong effect: a sphere on a plane under the spotlight agrees with a per-pixel analytic numpy reference.

The reference (game.bench.references, shared with the benchmark) ray-casts the exact sphere and plane through
every pixel centre and evaluates the Phong spotlight equation in world space, independently of lighting.glsl.
The GL frame is rendered into a float framebuffer, so only the shading differs, not 8-bit rounding.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.ndimage import binary_dilation

from game.bench.references import SpherePlane, Surface, phong_reference
from game.render.context import RenderContext
from game.render.effects import create_effect
from game.render.effects.base import DrawItem, Material, SceneView, SpotLight
from game.render.math3d import look_at, perspective, scale, translate
from tests.gl.golden import assert_matches_golden

SIZE = (256, 192)
EYE = np.array([0.4, 1.6, 4.2])
LOOK = np.array([0.0, 0.45, 0.0])
FOV, NEAR, FAR = 45.0, 0.1, 50.0
CENTER, RADIUS = np.array([0.0, 0.7, 0.0]), 0.7
PLANE_HALF = 2.5  # the plane is y = 0, |x| and |z| <= PLANE_HALF
LIGHT = SpotLight(position=np.array([1.6, 4.0, 2.4]), target=np.array([0.0, 0.2, 0.0]),
                  color=np.array([1.0, 0.95, 0.85]), inner_deg=18.0, outer_deg=30.0,
                  ambient=np.array([0.12, 0.12, 0.15]))
SPHERE_MAT = dict(base=np.array([0.85, 0.3, 0.2]), specular=np.array([0.6, 0.6, 0.6]), shininess=24.0)
PLANE_MAT = dict(base=np.array([0.3, 0.6, 0.9]), specular=np.array([0.25, 0.25, 0.25]), shininess=8.0)
SCENE = SpherePlane(CENTER, RADIUS, PLANE_HALF, Surface(**SPHERE_MAT), Surface(**PLANE_MAT))


@pytest.fixture(scope="module")
def scene(gl_window):
    """The sphere and plane draw items (module-scoped: built once) and the view."""
    ctx = gl_window.ctx
    ball = trimesh.creation.icosphere(subdivisions=5, radius=RADIUS)
    sphere = ctx.mesh({"in_position": ball.vertices, "in_normal": ball.vertices / RADIUS}, ball.faces,
                      label="test:sphere")
    h = PLANE_HALF
    corners = np.array([[-h, 0, -h], [h, 0, -h], [h, 0, h], [-h, 0, h]], np.float64)
    plane = ctx.mesh({"in_position": corners, "in_normal": np.tile([0.0, 1.0, 0.0], (4, 1))},
                     np.array([[0, 2, 1], [0, 3, 2]]), label="test:plane")
    model = np.eye(4)
    model[:3, 3] = CENTER
    items = [_item(sphere, model, SPHERE_MAT, "sphere"), _item(plane, np.eye(4), PLANE_MAT, "plane")]
    view = SceneView(view=look_at(EYE, LOOK), proj=perspective(FOV, SIZE[0] / SIZE[1], NEAR, FAR),
                     camera_position=EYE, size=SIZE, time=0.0, light=LIGHT)
    yield items, view
    sphere.release()
    plane.release()


def _item(mesh, model, mat, name) -> DrawItem:
    material = Material(base_color=np.append(mat["base"], 1.0), specular=mat["specular"], shininess=mat["shininess"])
    return DrawItem(mesh=mesh, model=model, material=material, name=name)


def render(ctx: RenderContext, items, view, dtype: str) -> np.ndarray:
    """RGBA of the Phong frame, top row first, in a float (``"f4"``) or 8-bit (``"u1"``) target."""
    color = ctx.texture2d(SIZE, 4, dtype, label="test:phong:color")
    depth = ctx.renderbuffer(SIZE, "depth24")
    target = ctx.framebuffer([color], depth)
    effect = create_effect(ctx, "phong")
    try:
        target.clear((0.0, 0.0, 0.0, 0.0))
        assert effect.render(items, view) == ["lit"]
        return target.read(4, dtype)
    finally:
        effect.release()
        for obj in (target, depth, color):
            obj.release()


def reference(view: SceneView) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(RGB in 0..1, covered mask, sphere mask) of the exact scene (game.bench.references)."""
    return phong_reference(view, SCENE)


# ---- tests ---------------------------------------------------------------------------------------------------


def test_phong_matches_the_analytic_reference(ctx: RenderContext, scene) -> None:
    items, view = scene
    frame = render(ctx, items, view, "f4")
    expected, covered_ref, sphere = reference(view)
    covered_gl = frame[..., 3] > 0.5
    covered = covered_ref | covered_gl
    error = np.abs(frame[..., :3] - expected).max(axis=-1)
    good = (error <= 2.0 / 255.0) & covered_ref & covered_gl  # a coverage disagreement counts as a miss
    # the scene must exercise every term: lit, in the soft cone edge, outside the cone, and a highlight
    spot_mix = np.unique(np.round(expected[covered_ref].sum(-1), 1)).size
    assert covered.sum() > 0.4 * SIZE[0] * SIZE[1] and spot_mix > 20
    assert expected.max() > 0.95  # the specular highlight saturates somewhere
    # each surface on its own (the sphere's silhouette pixels, where GL covers more or less, count as sphere)
    sphere_zone = sphere | (covered_gl & ~covered_ref) | binary_dilation(sphere, iterations=1) & covered
    for name, zone in (("sphere", sphere_zone & covered), ("plane", covered & ~sphere_zone), ("all", covered)):
        agreement = good[zone].mean()
        print(f"phong {name}: {agreement:.4%} of {zone.sum()} covered pixels within 2/255 "
              f"(max error {error[zone].max() * 255:.1f}/255)")
        assert zone.sum() > 3000
        assert agreement >= 0.995, f"{name}: only {agreement:.4%} of {zone.sum()} covered pixels within 2/255"


def test_phong_zero_normals_and_singular_scale_give_no_nan(ctx: RenderContext, scene) -> None:
    """Zero normals (safe_normalize in the shader) and a zero-scale model matrix (normal_matrix) stay finite."""
    items, view = scene
    ball = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
    normals = ball.vertex_normals.copy()
    normals[::2] = 0.0
    mesh = ctx.mesh({"in_position": ball.vertices, "in_normal": normals}, ball.faces, label="test:zero-normals")
    odd = [_item(mesh, translate(-1.2, 1.0, 0.5), SPHERE_MAT, "zero-normals"),
           _item(mesh, translate(1.2, 1.0, 0.5) @ scale(1.0, 0.0, 1.0), SPHERE_MAT, "flattened")]
    frame = render(ctx, [*items, *odd], view, "f4")
    assert np.isfinite(frame).all()
    assert frame[..., 3].sum() > render(ctx, items, view, "f4")[..., 3].sum()  # the odd items were drawn


def test_phong_is_finite_and_ambient_outside_the_cone(ctx: RenderContext, scene) -> None:
    items, view = scene
    frame = render(ctx, items, view, "f4")
    assert np.isfinite(frame).all()
    expected, covered, _ = reference(view)
    dark = covered & (frame[..., 3] > 0.5) & (np.abs(expected - LIGHT.ambient * PLANE_MAT["base"]).max(-1) < 1e-6)
    assert dark.sum() > 100  # part of the plane lies outside the cone: ambient only
    assert np.abs(frame[dark, :3] - LIGHT.ambient * PLANE_MAT["base"]).max() < 1.0 / 255.0


def test_phong_refuses_parameters(ctx: RenderContext) -> None:
    from game.render.effects import EffectError

    with pytest.raises(EffectError, match="phong effect: takes no parameters, got filter"):
        create_effect(ctx, "phong", {"filter": "gauss3"})


def test_phong_golden(ctx: RenderContext, scene) -> None:
    items, view = scene
    frame = render(ctx, items, view, "u1")
    assert_matches_golden(frame[..., :3], "phong_sphere", tol=6, max_fail=0.005)


def test_golden_helper_creates_only_on_request(tmp_path, monkeypatch) -> None:
    import tests.gl.golden as golden

    monkeypatch.setattr(golden, "GOLDEN_DIR", tmp_path)
    monkeypatch.delenv(golden.UPDATE_ENV, raising=False)
    image = np.zeros((10, 20, 3), np.uint8)
    with pytest.raises(AssertionError, match="is missing; run with CAM2DANCE_UPDATE_GOLDEN=1"):
        golden.assert_matches_golden(image, "probe")
    assert not (tmp_path / "probe.png").exists()
    monkeypatch.setenv(golden.UPDATE_ENV, "1")
    golden.assert_matches_golden(image, "probe")
    assert (tmp_path / "probe.png").exists()
    monkeypatch.delenv(golden.UPDATE_ENV)
    near = image.copy()
    near[0, :3] = 5  # 3 of 200 pixels off by 5
    golden.assert_matches_golden(near, "probe", tol=5, max_fail=0.0)  # within the per-pixel threshold
    golden.assert_matches_golden(near, "probe", tol=4, max_fail=0.02)  # few enough failing pixels
    with pytest.raises(AssertionError, match=r"1\.500% of pixels differ by more than 4"):
        golden.assert_matches_golden(near, "probe", tol=4, max_fail=0.01)
    with pytest.raises(AssertionError, match="size 20x10 but the frame is 10x10"):
        golden.assert_matches_golden(image[:, :10], "probe")
