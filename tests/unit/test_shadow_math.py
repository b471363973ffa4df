"""Shadow-map math without a GL context: the light's matrices, texel size, cache keys, the Poisson disk and
the shadow effect's parameter parsing."""

from __future__ import annotations

import os

# the modules under test import PyOpenGL (constants only, no context); its platform is fixed on first import
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import math  # noqa: E402
from dataclasses import replace  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from game.render import math3d  # noqa: E402
from game.render.effects.base import DrawItem, Material, SpotLight  # noqa: E402
from game.render.effects.shadow import FILTERS, ShadowParams  # noqa: E402
from game.render.shadow_map import (  # noqa: E402
    MAX_FOV_DEG,
    TEXTURE_FROM_CLIP,
    light_fov_deg,
    light_key,
    light_view,
    light_view_projection,
    poisson_disk,
    static_signature,
    texel_world_scale,
)

LIGHT = SpotLight(position=np.array([4.0, 8.0, 2.0]), target=np.array([0.0, 0.0, 0.5]), outer_deg=40.0,
                  near=0.5, far=50.0)


def _shadow_coords(light: SpotLight, points: np.ndarray) -> np.ndarray:
    return math3d.transform_points(TEXTURE_FROM_CLIP @ light_view_projection(light), np.atleast_2d(points))


coordinate = st.floats(-20.0, 20.0)


@given(st.tuples(coordinate, st.floats(0.5, 20.0), coordinate), st.floats(-1e-9, 1e-9),
       st.floats(-1e-9, 1e-9))
def test_light_straight_overhead_or_below_stays_finite(position, dx: float, dz: float) -> None:
    position = np.array(position)
    for target in (position + [dx, -5.0, dz], position + [dx, 5.0, dz]):  # down, and up
        light = SpotLight(position=position, target=target)
        matrix = light_view_projection(light)
        assert np.isfinite(matrix).all()
        assert abs(np.linalg.det(light_view(light)[:3, :3]) - 1.0) < 1e-9  # a proper rotation
        centre = _shadow_coords(light, target)[0]
        assert np.allclose(centre[:2], 0.5, atol=1e-9)


def test_target_maps_to_the_centre_and_the_cone_edge_to_the_map_edge() -> None:
    direction = LIGHT.direction
    centre = _shadow_coords(LIGHT, LIGHT.target)[0]
    assert np.allclose(centre[:2], 0.5)
    right = light_view(LIGHT)[0, :3]  # the light's x axis in world space
    tilt = math.radians(LIGHT.outer_deg)
    edge = LIGHT.position + 5.0 * (math.cos(tilt) * direction + math.sin(tilt) * right)
    assert np.allclose(_shadow_coords(LIGHT, edge)[0][:2], (1.0, 0.5))


def test_near_and_far_map_to_depth_zero_and_one() -> None:
    near, far = (LIGHT.position + d * LIGHT.direction for d in (LIGHT.near, LIGHT.far))
    assert np.allclose(_shadow_coords(LIGHT, np.array([near, far]))[:, 2], (0.0, 1.0))


def test_texel_world_scale_is_the_map_width_per_texel() -> None:
    distance, size = 7.0, 1024
    width = 2.0 * distance * math.tan(math.radians(LIGHT.outer_deg))
    assert texel_world_scale(LIGHT, size) * distance == pytest.approx(width / size)
    assert texel_world_scale(LIGHT, 2 * size) == pytest.approx(texel_world_scale(LIGHT, size) / 2)


def test_wide_cones_are_clamped() -> None:
    wide = replace(LIGHT, outer_deg=89.0)
    assert light_fov_deg(wide) == MAX_FOV_DEG
    assert np.isfinite(light_view_projection(wide)).all()


def test_light_key_follows_what_the_map_depends_on() -> None:
    key = light_key(LIGHT)
    assert light_key(replace(LIGHT, color=np.zeros(3), inner_deg=5.0, ambient=np.ones(3))) == key
    for changed in (replace(LIGHT, position=LIGHT.position + 0.01),
                    replace(LIGHT, target=LIGHT.target + 0.01),
                    replace(LIGHT, outer_deg=41.0), replace(LIGHT, near=1.0), replace(LIGHT, far=40.0)):
        assert light_key(changed) != key


def test_static_signature_follows_mesh_and_placement() -> None:
    mesh_a, mesh_b = object(), object()
    items = [DrawItem(mesh_a, np.eye(4), Material()), DrawItem(mesh_b, math3d.translate(1, 0, 0), Material())]
    key = static_signature(items)
    assert static_signature(list(items)) == key
    items[1].model = math3d.translate(1, 0, 1e-6)
    assert static_signature(items) != key
    assert static_signature(items[::-1]) != static_signature(items)


@pytest.mark.parametrize("count", [1, 4, 16, 32, 64])
def test_poisson_disk_is_spread_inside_the_unit_disk(count: int) -> None:
    points = poisson_disk(count)
    assert points.shape == (count, 2)
    assert (np.linalg.norm(points, axis=1) <= 1.0).all()
    assert np.array_equal(points, poisson_disk(count))  # deterministic: no frame-to-frame shimmer
    if count > 1:
        gaps = np.linalg.norm(points[:, None] - points[None], axis=2) + np.eye(count) * 9
        # random points would come within ~0.1/sqrt(n); best-candidate keeps them apart
        assert gaps.min() > 0.6 / math.sqrt(count)
        assert np.linalg.norm(points.mean(axis=0)) < 0.35  # no lopsided kernel


def test_poisson_disk_needs_a_point() -> None:
    with pytest.raises(ValueError, match="at least one"):
        poisson_disk(0)


# ---- parameters -----------------------------------------------------------------------------------------

def test_default_parameters() -> None:
    p = ShadowParams.parse({})
    assert (p.map_size, p.filter, p.poisson_taps, p.output) == (1024, "poisson", 16, "color")
    assert p.light_size > 0 and p.bias_slope > 0 and p.normal_offset > 0


def test_toml_ints_become_floats_and_radius_follows_the_filter() -> None:
    p = ShadowParams.parse({"bias_slope": 2, "map_size": 512.0, "filter": "poisson", "poisson_radius": 3})
    assert isinstance(p.bias_slope, float) and p.map_size == 512 and isinstance(p.map_size, int)
    assert p.radius == 3.0
    radii = [ShadowParams.parse({"filter": f}).radius for f in FILTERS]
    assert radii[0] == 0.0 and radii[1] < radii[2]  # none < bilinear < gauss3


def test_bias_grows_with_the_filter_radius() -> None:
    order = [ShadowParams.parse({"filter": f}) for f in ("none", "bilinear", "gauss3", "poisson")]
    assert [p.radius for p in order] == [0.0, 1.0, 1.5, 2.5]
    biases = np.array([p.bias for p in order])  # rows: filters; columns: slope, constant, normal offset
    assert np.all(np.diff(biases, axis=0) > 0)
    assert tuple(biases[0]) == (1.0, 2.0, 0.5)  # no filter: the configured values unchanged
    wide = ShadowParams.parse({"filter": "poisson", "poisson_radius": 5})
    assert wide.bias[0] == pytest.approx(6.0) and wide.bias[2] > order[-1].bias[2]


@pytest.mark.parametrize(("params", "message"), [
    ({"map_size": 1000}, "map_size must be one of"),
    ({"filter": "blur"}, "filter must be one of"),
    ({"poisson_taps": 0}, "poisson_taps must be 1..64"),
    ({"poisson_taps": 3.5}, "poisson_taps must be an int"),
    ({"map_size": float("inf")}, "map_size must be an int"),
    ({"bias_slope": -1.0}, "bias_slope must be a finite number >= 0"),
    ({"normal_offset": float("nan")}, "normal_offset must be a finite number"),
    ({"light_size": "big"}, "light_size must be a float"),
    ({"bias_constant": True}, "bias_constant must be a float"),
    ({"dynamic_update": "swap"}, "dynamic_update must be one of"),
    ({"shadow_size": 1024}, "unknown parameter"),
])
def test_bad_parameters_name_the_key(params: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ShadowParams.parse(params)
