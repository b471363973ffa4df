"""Shadow masks from the renderer against shadow rays cast by trimesh from the same surface points.

The mask rendering and the rays live in game.bench.shadow_truth (shared with the benchmark).

Scene: a 10x10 ground quad, a box and a sphere floating above it, a spotlight from the side. The shadow
effect renders its mask variant (``output="mask"``): per pixel the visibility, the world position and
the world normal. From each such point trimesh casts a ray toward the light (embree when installed, else
its own ray engine); a hit means "in shadow". The renderer calls a pixel shadowed when visibility < 0.5.

Which pixels count: every covered pixel (160x120 mask) that the light can reach in principle, i.e. inside
the outer cone and facing the light (N.L > 0 with the interpolated normal). The others are not compared,
since there the direct light is zero whatever the shadow test says; their number is printed. Edge pixels
are NOT excluded: a misclassified pixel counts wherever it lies. The printout splits the misclassified
pixels by their distance to the nearest true shadow boundary (a pixel whose 4-neighbour has the other
true class): <= 1 px, 1-3 px, farther. The farther ones, where acne or light leaks would show, are held
to a separate small bound; two penumbrae merging across a narrow lit gap (poisson at 256) also land there.

Bounds: the error band along shadow edges is a few texels wide, so its pixel count halves as the map size
doubles; each bound is C * 256 / size + a floor of 4 px (sampling noise of a ~1/8 px band), with C about
twice the count measured at 256 on llvmpipe. Every filter is checked at 256, 512, 1024 and 2048; for
"none" and "bilinear" the measured count must also fall at least 4x over those three doublings. PCSS
penumbrae are physical (light_size), but thresholding at 0.5 keeps the hard edge line. Measured on llvmpipe
at 256/512/1024/2048: none 21/10/6/2, bilinear 25/14/5/3, gauss3 29/16/7/3, poisson 33/19/8/3, pcss
22/14/7/6 of 8301 counted pixels.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import NamedTuple

import numpy as np
import pytest
import trimesh

from game.bench.shadow_truth import Mask, Truth, misclassified, render_mask, shadow_truth
from game.render import math3d
from game.render.context import RenderContext
from game.render.effects.base import DrawItem, Material, SceneView, SpotLight
from game.render.window import Window

MASK_SIZE = (160, 120)
LIGHT = SpotLight(position=np.array([6.0, 7.0, 2.5]), target=np.zeros(3), inner_deg=35.0, outer_deg=45.0,
                  near=1.0, far=30.0)
EYE = np.array([3.0, 6.0, 9.5])
# misclassified-pixel bound at 256 (halving per doubling) and its floor, per filter
BOUND_AT_256 = {"none": 42, "bilinear": 50, "gauss3": 58, "poisson": 66, "pcss": 44}
FLOOR = 4
INTERIOR_BOUND = 10  # misclassified pixels farther than EDGE_PX from every true shadow edge
EDGE_PX = 3


class TruthScene(NamedTuple):
    items: list[DrawItem]
    view: SceneView
    rays: trimesh.Trimesh  # every surface in one mesh, for the shadow rays


def _ground(half: float) -> trimesh.Trimesh:
    corners = np.array([[-half, 0, -half], [half, 0, -half], [half, 0, half], [-half, 0, half]], float)
    return trimesh.Trimesh(corners, [[0, 2, 1], [0, 3, 2]], process=False)


@pytest.fixture(scope="module")
def scene(gl_window: Window) -> Iterator[TruthScene]:
    ctx = gl_window.ctx
    box = trimesh.creation.box((1.2, 1.2, 1.2))
    box.unmerge_vertices()  # flat faces: corner-shared vertices would give averaged (rounded) normals
    box.apply_translation((-1.3, 1.5, 0.2))
    sphere = trimesh.creation.icosphere(3, radius=0.8)
    sphere.apply_translation((1.3, 1.6, 0.4))
    shapes = [_ground(5.0), box, sphere]
    meshes = [ctx.mesh({"in_position": s.vertices, "in_normal": s.vertex_normals}, s.faces, label="truth")
              for s in shapes]
    items = [DrawItem(mesh, np.eye(4), Material()) for mesh in meshes]
    view = SceneView(math3d.look_at(EYE, (0.0, 0.5, 0.0)), math3d.perspective(50.0, 4 / 3, 0.5, 50.0), EYE,
                     MASK_SIZE, 0.0, LIGHT)
    yield TruthScene(items, view, trimesh.util.concatenate(shapes))
    for mesh in meshes:
        mesh.release()


@pytest.fixture(scope="module")
def truth(gl_window: Window, scene: TruthScene) -> tuple[Mask, Truth]:
    mask = render_mask(gl_window.ctx, scene.items, scene.view, filter="none", map_size=1024)
    return mask, shadow_truth(mask, scene.rays, LIGHT)


def bound(filter_name: str, size: int) -> int:
    """The stated misclassification bound: halves per map-size doubling, above a small floor."""
    return BOUND_AT_256[filter_name] * 256 // size + FLOOR


def check_mask(ctx: RenderContext, scene: TruthScene, truth: tuple[Mask, Truth], filter_name: str,
               size: int) -> int:
    """Render one mask, compare it with the rays, print the counts, assert the bounds; the error count."""
    reference, t = truth
    mask = render_mask(ctx, scene.items, scene.view, filter=filter_name, map_size=size)
    assert np.array_equal(mask.covered, reference.covered)
    assert np.allclose(mask.world[mask.covered], reference.world[mask.covered], atol=1e-5)
    wrong = misclassified(mask, t)
    near = int((wrong & (t.distance <= 1)).sum())
    band = int((wrong & (t.distance > 1) & (t.distance <= EDGE_PX)).sum())
    interior = int((wrong & (t.distance > EDGE_PX)).sum())
    limit = bound(filter_name, size)
    print(f"\n{filter_name:8s} {size:5d}: misclassified {int(wrong.sum()):3d} of {int(t.counted.sum())} "
          f"counted "
          f"(<=1 px from a true edge {near}, 1-{EDGE_PX} px {band}, farther {interior}); bound {limit}")
    assert wrong.sum() <= limit
    assert interior <= INTERIOR_BOUND
    return int(wrong.sum())


def test_truth_scene_is_meaningful(truth: tuple[Mask, Truth]) -> None:
    mask, t = truth
    counted = int(t.counted.sum())
    print(f"\ncovered {int(mask.covered.sum())}, counted {counted}, truly shadowed {int(t.shadowed.sum())}, "
          f"boundary {int(t.boundary.sum())}; not compared: facing away {t.facing_away}, "
          f"outside cone {t.outside_cone}")
    assert counted > 0.9 * mask.covered.sum()
    assert 0.04 * counted < t.shadowed.sum() < 0.5 * counted  # both classes well represented
    assert t.boundary.sum() > 150  # long shadow boundaries: the bounds are not met trivially


@pytest.mark.parametrize("filter_name", ["none", "bilinear"])
def test_error_halves_as_map_size_doubles(ctx: RenderContext, scene: TruthScene, truth: tuple[Mask, Truth],
                                          filter_name: str) -> None:
    errors = [check_mask(ctx, scene, truth, filter_name, size) for size in (256, 512, 1024, 2048)]
    assert errors[0] > 3 * FLOOR  # the coarse map really errs: the trend below is measurable
    assert errors[-1] <= errors[0] / 4  # three doublings: 1/8 ideally, sampling noise allowed


@pytest.mark.parametrize(("filter_name", "size"),
                         [(f, s) for f in ("gauss3", "poisson", "pcss") for s in (256, 512, 1024, 2048)])
def test_filtered_mask_matches_shadow_rays(ctx: RenderContext, scene: TruthScene, truth: tuple[Mask, Truth],
                                           filter_name: str, size: int) -> None:
    check_mask(ctx, scene, truth, filter_name, size)
