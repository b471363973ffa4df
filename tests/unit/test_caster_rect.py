"""The light-space rectangle a moving shadow caster can touch (game.render.shadow_map.caster_rect)."""

from __future__ import annotations

import numpy as np

from game.render.effects.base import DrawItem, Material, SpotLight
from game.render.shadow_map import caster_rect, light_view_projection, rect_union

LIGHT = SpotLight(position=np.array([0.0, 10.0, 0.0]), target=np.zeros(3), outer_deg=40.0, near=1.0, far=50.0)


def _item(bounds) -> DrawItem:
    return DrawItem(mesh=None, model=np.eye(4), material=Material(), static=False,
                    bounds=None if bounds is None else np.asarray(bounds, float))


def _project(points: np.ndarray, size: int) -> np.ndarray:
    clip = np.c_[points, np.ones(len(points))] @ light_view_projection(LIGHT).T
    return (clip[:, :2] / clip[:, 3:] * 0.5 + 0.5) * size


def test_the_rectangle_holds_every_projected_point_of_the_bounds() -> None:
    rng = np.random.default_rng(3)
    lo, hi = np.array([1.0, 0.0, -2.0]), np.array([2.0, 1.8, -1.0])
    x0, y0, x1, y1 = caster_rect([_item([lo, hi])], light_view_projection(LIGHT), 1024)
    texels = _project(lo + rng.random((500, 3)) * (hi - lo), 1024)
    assert (texels[:, 0] >= x0).all() and (texels[:, 0] < x1).all()
    assert (texels[:, 1] >= y0).all() and (texels[:, 1] < y1).all()
    assert (x1 - x0) * (y1 - y0) < 1024 * 1024 / 20  # a dancer-sized box is a small part of the map


def test_no_bounds_or_a_point_behind_the_light_means_the_whole_map() -> None:
    vp = light_view_projection(LIGHT)
    assert caster_rect([_item(None)], vp, 512) == (0, 0, 512, 512)
    assert caster_rect([_item([[-1, 9, -1], [1, 12, 1]])], vp, 512) == (0, 0, 512, 512)  # reaches above the light


def test_rectangles_are_clamped_to_the_map_and_united() -> None:
    x0, y0, x1, y1 = caster_rect([_item([[-100, 0, -100], [100, 1, 100]])], light_view_projection(LIGHT), 256)
    assert (x0, y0, x1, y1) == (0, 0, 256, 256)
    assert rect_union(None, (1, 2, 3, 4)) == (1, 2, 3, 4)
    assert rect_union((0, 5, 3, 9), (2, 1, 6, 4)) == (0, 1, 6, 9)
