"""The shadow effect in real GL: pass list and caching, moving casters, bias (acne, contact), the frustum's
border, a light straight overhead, a golden image and GL ownership.

Masks come from the effect's mask variant (see test_shadow_truth.render_mask): per pixel the visibility
and the world position and normal, so each check can select surface points by where they are.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pytest
import trimesh
from OpenGL import GL

from game.bench.dynamic import measure
from game.render import math3d
from game.render.context import RenderContext
from game.render.effects.base import DrawItem, Material, SceneView, SpotLight
from game.render.effects.shadow import FILTERS, ShadowEffect, ShadowParams
from game.render.shadow_map import DEFAULT_DYNAMIC_UPDATE, light_view_projection
from game.render.textures import Framebuffer
from tests.gl.test_shadow_truth import Mask, render_mask

SIZE = (256, 192)
SIDE_LIGHT = SpotLight(position=np.array([5.0, 6.0, 1.0]), target=np.zeros(3), inner_deg=35.0, outer_deg=45.0,
                       near=1.0, far=30.0)


def _mesh(ctx: RenderContext, shape: trimesh.Trimesh):
    attributes = {"in_position": shape.vertices, "in_normal": shape.vertex_normals}
    return ctx.mesh(attributes, shape.faces, label="shadow-test")


def _ground(ctx: RenderContext, half: float = 5.0):
    corners = np.array([[-half, 0, -half], [half, 0, -half], [half, 0, half], [-half, 0, half]], float)
    shape = trimesh.Trimesh(corners, [[0, 2, 1], [0, 3, 2]], process=False)
    return _mesh(ctx, shape)


def _box(ctx: RenderContext, extents=(1.0, 1.0, 1.0)):
    shape = trimesh.creation.box(extents)
    shape.unmerge_vertices()  # flat faces
    return _mesh(ctx, shape)


def _sphere(ctx: RenderContext, radius: float = 0.7):
    return _mesh(ctx, trimesh.creation.icosphere(3, radius=radius))


def _view(light: SpotLight, eye=(3.0, 6.0, 9.0), target=(0.0, 0.5, 0.0), size=SIZE, fov: float = 45.0):
    eye = np.asarray(eye, float)
    return SceneView(math3d.look_at(eye, np.asarray(target, float)),
                     math3d.perspective(fov, size[0] / size[1], 0.3, 60.0), eye, size, 0.0, light)


def _item(mesh, model=None, static=True, color=(0.8, 0.8, 0.8, 1.0)) -> DrawItem:
    return DrawItem(mesh, np.eye(4) if model is None else model, Material(base_color=np.array(color)),
                    static=static)


@pytest.fixture
def stage(ctx: RenderContext) -> Iterator[dict]:
    """Meshes for one test: a ground quad, a unit box, a sphere; released afterwards."""
    meshes = {"ground": _ground(ctx), "box": _box(ctx), "sphere": _sphere(ctx)}
    yield meshes
    for mesh in meshes.values():
        mesh.release()


@pytest.fixture
def target(ctx: RenderContext) -> Iterator[Framebuffer]:
    color = ctx.texture2d(SIZE, 4, filter="nearest")
    depth = ctx.renderbuffer(SIZE, "depth24")
    framebuffer = ctx.framebuffer([color], depth)
    yield framebuffer
    for obj in (framebuffer, color, depth):
        obj.release()


def _frame(effect: ShadowEffect, items, view, target: Framebuffer) -> list[str]:
    target.clear((0.1, 0.1, 0.15, 1.0))
    return effect.render(items, view)


def _ground_points(mask: Mask) -> np.ndarray:
    return mask.covered & (np.abs(mask.world[..., 1]) < 1e-4) & (mask.normal[..., 1] > 0.99)


def _light_clip(light: SpotLight, points: np.ndarray) -> np.ndarray:
    homogeneous = np.concatenate([points, np.ones(points.shape[:-1] + (1,))], axis=-1)
    return homogeneous @ light_view_projection(light).T


# ---- passes and the static cache ----------------------------------------------------------------------

def test_second_frame_reuses_the_static_map(ctx: RenderContext, stage, target) -> None:
    effect = ShadowEffect(ctx, {"map_size": 256, "filter": "bilinear"})
    items = [_item(stage["ground"]), _item(stage["box"], math3d.translate(0, 1.5, 0))]
    view = _view(SIDE_LIGHT)
    assert "outline" not in effect.passes
    assert _frame(effect, items, view, target) == ["shadow_map", "lit"]
    first = target.read_rgb()
    ctx.begin_frame()
    assert _frame(effect, items, view, target) == ["lit"]
    assert ctx.frame_stats()["by_function"].get("glPolygonOffset", 0) == 0  # no depth pass at all
    assert np.array_equal(target.read_rgb(), first)
    moved_light = replace(SIDE_LIGHT, position=np.array([5.0, 6.0, -1.0]))
    assert _frame(effect, items, _view(moved_light), target) == ["shadow_map", "lit"]
    assert _frame(effect, items, _view(moved_light), target) == ["lit"]
    effect.invalidate_static()
    assert _frame(effect, items, _view(moved_light), target) == ["shadow_map", "lit"]
    items[1] = _item(stage["box"], math3d.translate(0.5, 1.5, 0))  # static geometry replaced: new placement
    assert _frame(effect, items, _view(moved_light), target) == ["shadow_map", "lit"]
    assert (effect.static_renders, effect.dynamic_updates) == (4, 0)
    effect.release()


@pytest.mark.parametrize("update", ["blit", "copy", "redraw"])
def test_moving_caster_updates_only_the_dynamic_part(ctx: RenderContext, stage, target, update: str) -> None:
    effect = ShadowEffect(ctx, {"map_size": 512, "filter": "bilinear", "dynamic_update": update})
    dancer = _item(stage["sphere"], math3d.translate(-1.0, 1.2, 0.0), static=False)
    items = [_item(stage["ground"]), _item(stage["box"], math3d.translate(1.0, 1.5, 0)), dancer]
    view = _view(SIDE_LIGHT)
    first = _frame(effect, items, view, target)
    cached = update != "redraw"
    expected = ["shadow_map", "shadow_dynamic", "lit"] if cached else ["shadow_dynamic", "lit"]
    assert first == expected
    ctx.begin_frame()
    assert _frame(effect, items, view, target) == ["shadow_dynamic", "lit"]
    calls = ctx.frame_stats()["by_function"]
    if cached:  # static depth copied, then only the dancer drawn: 1 depth draw + 3 lit draws
        copier = "glBlitFramebuffer" if update == "blit" else "glCopyImageSubData"
        assert calls.get(copier) == 1 and calls["glDrawElements"] == 1 + 3
    else:  # every caster re-drawn: 3 depth draws + 3 lit draws
        assert "glBlitFramebuffer" not in calls and calls["glDrawElements"] == 3 + 3
    dancer.model = math3d.translate(-1.0, 1.2, 1.0)
    assert _frame(effect, items, view, target) == ["shadow_dynamic", "lit"]
    assert effect.dynamic_updates == 3
    assert effect.static_renders == (1 if cached else 0)
    assert set(effect.passes) >= {"shadow_map", "shadow_dynamic", "lit"}
    effect.release()


def test_blit_copy_and_redraw_give_the_same_shadows(ctx: RenderContext, stage) -> None:
    dancer = _item(stage["sphere"], math3d.translate(-1.0, 1.2, 0.5), static=False)
    items = [_item(stage["ground"]), _item(stage["box"], math3d.translate(1.0, 1.5, 0)), dancer]
    view = _view(SIDE_LIGHT)
    masks = [render_mask(ctx, items, view, map_size=512, dynamic_update=u) for u in ("blit", "copy", "redraw")]
    ground = _ground_points(masks[0])
    assert (masks[0].visibility[ground] < 0.5).mean() > 0.05  # both casters' shadows are there
    assert np.array_equal(masks[0].visibility, masks[1].visibility)
    assert np.array_equal(masks[0].visibility, masks[2].visibility)


def test_the_default_update_is_far_cheaper_than_redrawing(ctx: RenderContext) -> None:
    """The benchmark's stage (~60k static vertices, a moving 5k-triangle caster): a cached map wins by far."""
    times = measure(ctx, sizes=(512,), frames=3)
    print({key: f"{ms:.1f} ms" for key, ms in times.items()})
    assert times[(DEFAULT_DYNAMIC_UPDATE, 512)] * 4 < times[("redraw", 512)]


def test_moving_the_dancer_moves_its_shadow(ctx: RenderContext, stage) -> None:
    box = _item(stage["box"], math3d.translate(1.0, 1.5, -1.0))
    dancer = _item(stage["sphere"], math3d.translate(-1.5, 1.2, 0), static=False)
    before = [_item(stage["ground"]), box, dancer]
    after = [*before[:2], _item(stage["sphere"], math3d.translate(-1.5, 1.2, 1.5), static=False)]
    view = _view(SIDE_LIGHT)
    a, b = (render_mask(ctx, items, view, map_size=512) for items in (before, after))
    ground = _ground_points(a)
    shadow_a, shadow_b = ((m.visibility < 0.5) & ground for m in (a, b))
    centroid_z = [m.world[s][:, 2].mean() for m, s in ((a, shadow_a), (b, shadow_b))]
    assert centroid_z[1] > centroid_z[0] + 0.3  # the shadows followed the sphere toward +z


# ---- bias: acne and contact ---------------------------------------------------------------------------

ACNE_LIGHT = SpotLight(position=np.array([6.0, 5.0, 2.0]), target=np.zeros(3), inner_deg=40.0, outer_deg=50.0,
                       near=1.0, far=30.0)  # ~52 degrees off the plane's normal at the centre


def _lit_ground_shadowed_fraction(ctx: RenderContext, stage, light: SpotLight, **params: object) -> float:
    """Fraction of the ground (the only caster) inside the cone that the effect calls shadowed."""
    view = _view(light, eye=(0.0, 7.0, 7.0), target=(0.0, 0.0, 0.0))
    mask = render_mask(ctx, [_item(stage["ground"])], view, **params)
    lit = _ground_points(mask) & (mask.spot > 0.0)  # inside the spot cone
    assert lit.sum() > 0.5 * SIZE[0] * SIZE[1]
    return float((mask.visibility[lit] < 0.98).mean())


@pytest.mark.parametrize("size", [256, 2048])
@pytest.mark.parametrize("filter_name", FILTERS)
def test_default_bias_leaves_no_acne(ctx: RenderContext, stage, filter_name: str, size: int) -> None:
    lights = (ACNE_LIGHT, replace(ACNE_LIGHT, position=np.array([0.0, 8.0, 0.0])),  # slanted, head-on,
              replace(ACNE_LIGHT, position=np.array([7.0, 2.5, 0.0])))  # grazing (~20 degrees above)
    for light in lights:
        assert _lit_ground_shadowed_fraction(ctx, stage, light, filter=filter_name, map_size=size) <= 0.001


@pytest.mark.parametrize("filter_name", FILTERS)
def test_zero_bias_shows_acne(ctx: RenderContext, stage, filter_name: str) -> None:
    no_bias = {"bias_slope": 0.0, "bias_constant": 0.0, "normal_offset": 0.0, "filter": filter_name}
    fraction = _lit_ground_shadowed_fraction(ctx, stage, ACNE_LIGHT, **no_bias)
    print(f"\n{filter_name}: darkened fraction of a lit plane without bias: {fraction:.1%}")
    assert fraction > 0.3


def _contact_strip(ctx: RenderContext, stage, mesh, height: float,
                   **params: object) -> tuple[Mask, np.ndarray]:
    """Mask of a box of ``height`` resting on the ground, and its ground pixels on the shadow side by
    distance from the box's face (-x; the light is at +x), within the box's z extent. A 2048 map unless
    ``params`` name another."""
    items = [_item(stage["ground"]), _item(mesh, math3d.translate(0.0, height / 2, 0.0))]
    params = {"map_size": 2048, **params}
    mask = render_mask(ctx, items, _view(SIDE_LIGHT, eye=(-2.5, 2.0, 2.5), target=(-0.7, 0.0, 0.0)), **params)
    x, z = mask.world[..., 0], mask.world[..., 2]
    distance = np.where(_ground_points(mask) & (np.abs(z) < 0.4) & (x < -0.5), -0.5 - x, np.inf)
    return mask, distance


@pytest.mark.parametrize("filter_name", FILTERS)
def test_shadow_touches_a_resting_box(ctx: RenderContext, stage, filter_name: str) -> None:
    mask, distance = _contact_strip(ctx, stage, stage["box"], 1.0, filter=filter_name)
    contact = distance < 0.05  # ~6 texels of a 2048 map: all truly in the box's shadow
    assert contact.sum() >= 40 and (mask.visibility[contact] < 0.5).all()


@pytest.mark.parametrize("filter_name", FILTERS)
def test_thin_plate_keeps_its_shadow(ctx: RenderContext, filter_name: str, stage) -> None:
    # a 0.1 plate on the ground: its shadow is a ~0.09 strip beside it; a bias over ~0.1 world would lose it
    plate = _box(ctx, (1.0, 0.1, 1.0))
    mask, distance = _contact_strip(ctx, stage, plate, 0.1, filter=filter_name)
    contact = distance < 0.04
    assert contact.sum() >= 30 and (mask.visibility[contact] < 0.5).all()
    detached, distance = _contact_strip(ctx, stage, plate, 0.1, filter=filter_name, bias_slope=20.0)
    assert (detached.visibility[distance < 0.04] >= 0.5).mean() > 0.5  # an exaggerated bias loses it
    plate.release()


def test_the_default_setting_keeps_a_thin_plates_shadow(ctx: RenderContext, stage) -> None:
    """The effect's default (poisson on a 1024 map, from the benchmark's front) still shadows beside a 0.1 plate."""
    plate = _box(ctx, (1.0, 0.1, 1.0))
    defaults = ShadowParams()
    mask, distance = _contact_strip(ctx, stage, plate, 0.1, map_size=defaults.map_size, filter=defaults.filter)
    contact = distance < 0.04
    assert contact.sum() >= 30 and (mask.visibility[contact] < 0.5).mean() > 0.95
    plate.release()


def test_pcss_hardens_at_contact(ctx: RenderContext, stage) -> None:
    """A tall pole: its shadow is soft far from it and hard near its base (gauss3: as hard everywhere)."""
    pole = _box(ctx, (0.3, 2.5, 0.3))
    items = [_item(stage["ground"]), _item(pole, math3d.translate(0.0, 1.25, 0.0))]
    view = _view(SIDE_LIGHT, eye=(-1.5, 6.0, 2.0), target=(-1.2, 0.0, 0.0))
    softness = {}
    for filter_name in ("pcss", "gauss3"):
        mask = render_mask(ctx, items, view, filter=filter_name, map_size=1024)
        ground = _ground_points(mask)
        x = mask.world[..., 0]
        shaded = ground & (mask.visibility < 0.95)
        partial = shaded & (mask.visibility > 0.05)
        zones = (x < -0.3) & (x > -0.8), (x < -1.6) & (x > -2.1)  # near the base, near the tip
        softness[filter_name] = tuple(float((partial & zone).sum() / (shaded & zone).sum()) for zone in zones)
    print(f"\npenumbra share of the shadow near the base / near the tip: {softness}")
    (near_pcss, far_pcss), (near_fixed, far_fixed) = softness["pcss"], softness["gauss3"]
    assert far_pcss > 2 * near_pcss  # soft far away, hard near the base...
    assert near_pcss < 1.5 * near_fixed  # ...about as hard as the 3x3 kernel there
    assert far_pcss > 2 * far_fixed  # while the fixed kernel stays as hard far away
    pole.release()


# ---- the light's frustum ------------------------------------------------------------------------------

def test_light_straight_overhead(ctx: RenderContext, stage) -> None:
    light = SpotLight(position=np.array([0.0, 8.0, 0.0]), target=np.zeros(3), inner_deg=30.0, outer_deg=40.0)
    assert np.isfinite(light_view_projection(light)).all()
    items = [_item(stage["ground"]), _item(stage["sphere"], math3d.translate(0.0, 2.0, 0.0))]
    mask = render_mask(ctx, items, _view(light, eye=(0.0, 5.0, 6.0), target=(0.0, 0.0, 0.0)), map_size=1024)
    ground = _ground_points(mask)
    radius = np.linalg.norm(mask.world[..., [0, 2]], axis=-1)
    umbra = ground & (radius < 0.8)  # the shadow's radius is 0.7 * 8 / 6 = 0.93
    outside = ground & (radius > 1.1) & (radius < 3.0)
    assert umbra.sum() > 200 and outside.sum() > 1000
    assert (mask.visibility[umbra] < 0.5).all() and (mask.visibility[outside] > 0.5).all()


def test_outside_the_frustum_counts_as_lit(ctx: RenderContext, stage) -> None:
    # a plate above the ground fills the whole (narrow) map: clamping to the edge texels would shadow the
    # ground outside the frustum as well; the border rule keeps it lit
    plate = _ground(ctx, 3.0)
    light = SpotLight(position=np.array([0.0, 6.0, 0.0]), target=np.zeros(3), inner_deg=10.0, outer_deg=15.0,
                      near=1.0, far=30.0)
    items = [_item(stage["ground"]), _item(plate, math3d.translate(0.0, 3.0, 0.0))]
    view = _view(light, eye=(5.0, 1.5, 5.0), target=(0.0, 0.0, 0.0))
    for filter_name in FILTERS:
        mask = render_mask(ctx, items, view, filter=filter_name, map_size=256)
        ground = _ground_points(mask)
        clip = _light_clip(light, mask.world)
        inside = (np.abs(clip[..., :3]) < 0.95 * clip[..., 3:4]).all(axis=-1)
        beyond = (np.abs(clip[..., :2]) > 1.05 * clip[..., 3:4]).any(axis=-1)
        assert (ground & inside).sum() > 50 and (ground & beyond).sum() > 1000
        assert (mask.visibility[ground & inside] < 0.5).all()  # under the plate, inside the map: shadow
        assert (mask.visibility[ground & beyond] == 1.0).all()  # off the map: lit, exactly
    short = replace(light, far=4.0)  # the ground (6 away) lies beyond the far plane, the plate (3) before it
    mask = render_mask(ctx, items, _view(short, eye=(5.0, 1.5, 5.0), target=(0.0, 0.0, 0.0)), map_size=256)
    assert (mask.visibility[_ground_points(mask)] == 1.0).all()
    behind = SpotLight(position=np.array([0.0, 1.0, 0.0]), target=np.array([5.0, 1.0, 0.0]), outer_deg=30.0)
    mask = render_mask(ctx, items, _view(behind, eye=(0.0, 6.0, 6.0), target=(0.0, 0.0, 0.0)), map_size=256)
    back = _ground_points(mask) & (mask.world[..., 0] < -0.5)  # behind the light (clip w < 0)
    assert back.sum() > 1000 and (mask.visibility[back] == 1.0).all()
    plate.release()


# ---- colour, golden images, ownership -------------------------------------------------------------------

def _golden_scene(stage) -> list[DrawItem]:
    return [_item(stage["ground"]),
            _item(stage["box"], math3d.translate(-1.2, 1.3, 0.2), color=(0.9, 0.4, 0.3, 1)),
            _item(stage["sphere"], math3d.translate(1.2, 1.4, 0.4), color=(0.3, 0.5, 0.9, 1))]


def test_shadows_keep_the_ambient_term(ctx: RenderContext, stage, target) -> None:
    effect = ShadowEffect(ctx, {"map_size": 1024})
    items, view = _golden_scene(stage), _view(SIDE_LIGHT)
    _frame(effect, items, view, target)
    image = target.read_rgb().astype(float) / 255.0
    mask = render_mask(ctx, items, view, map_size=1024)
    ground = _ground_points(mask)
    umbra = image[ground & (mask.visibility == 0.0)]
    assert len(umbra) > 200
    ambient = SIDE_LIGHT.ambient * 0.8  # ambient * base colour, the direct term gone
    assert np.abs(umbra - ambient).max() <= 2.0 / 255.0
    assert image[ground & (mask.visibility == 1.0)].mean() > 3 * ambient.mean()
    effect.release()


def test_textured_material_modulates_the_base_colour(ctx: RenderContext, target) -> None:
    half = 5.0
    corners = np.array([[-half, 0, -half], [half, 0, -half], [half, 0, half], [-half, 0, half]], float)
    attributes = {"in_position": corners, "in_normal": np.tile([0.0, 1.0, 0.0], (4, 1)),
                  "in_uv": np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)}
    ground = ctx.mesh(attributes, np.array([[0, 2, 1], [0, 3, 2]]))
    checker = np.array([[[255, 0, 0, 255], [0, 255, 0, 255]], [[0, 255, 0, 255], [255, 0, 0, 255]]], np.uint8)
    texture = ctx.texture2d((2, 2), 4, data=checker, filter="nearest")
    item = DrawItem(ground, np.eye(4), Material(base_color=np.ones(4), texture=texture))
    effect = ShadowEffect(ctx, {"map_size": 256})
    light = SpotLight(position=np.array([0.0, 8.0, 0.0]), target=np.zeros(3), inner_deg=50.0, outer_deg=60.0)
    _frame(effect, [item], _view(light, eye=(0.0, 9.0, 0.1), target=(0.0, 0.0, 0.0)), target)
    image = target.read_rgb().astype(int)
    red = (image[..., 0] > 100) & (image[..., 1] < 40)
    green = (image[..., 1] > 100) & (image[..., 0] < 40)
    assert red.mean() > 0.2 and green.mean() > 0.2  # both checker colours, lit, on the ground
    for obj in (effect, texture, ground):
        obj.release()


@pytest.mark.parametrize("filter_name", ["gauss3", "pcss"])
def test_golden_image(ctx: RenderContext, stage, target, filter_name: str) -> None:
    from tests.gl.golden import assert_matches_golden

    effect = ShadowEffect(ctx, {"map_size": 1024, "filter": filter_name})
    _frame(effect, _golden_scene(stage), _view(SIDE_LIGHT), target)
    assert_matches_golden(target.read_rgb(), f"shadow_{filter_name}")
    effect.release()


def test_render_restores_the_callers_target(ctx: RenderContext, stage, target) -> None:
    effect = ShadowEffect(ctx, {"map_size": 256})
    target.clear()
    ctx.set_viewport((10, 20, 100, 80))
    effect.render(_golden_scene(stage), _view(SIDE_LIGHT))
    assert int(GL.glGetIntegerv(GL.GL_DRAW_FRAMEBUFFER_BINDING)) == target.glo
    assert tuple(int(v) for v in GL.glGetIntegerv(GL.GL_VIEWPORT)) == (10, 20, 100, 80)
    effect.release()


def test_release_balances_every_kind(ctx: RenderContext) -> None:
    own = RenderContext(screen_size=ctx.screen.size)  # a second owner on the same GL context: its own counts
    meshes = [_ground(own), _sphere(own)]
    items = [_item(meshes[0]), _item(meshes[1], math3d.translate(0, 1.5, 0), static=False)]
    color = own.texture2d(SIZE, 4)
    depth = own.renderbuffer(SIZE, "depth24")
    framebuffer = own.framebuffer([color], depth)
    for params in [{"filter": f, "map_size": 256} for f in FILTERS] + [{"output": "mask", "map_size": 512},
                                                                       {"dynamic_update": "redraw"}]:
        effect = ShadowEffect(own, params)
        framebuffer.clear()
        for _ in range(2):
            effect.render(items, _view(SIDE_LIGHT))
        effect.release()
    for obj in (*meshes, framebuffer, color, depth):
        obj.release()
    stats = own.stats()
    assert stats["sampler"]["created"] == len(FILTERS) + 2
    assert all(s["created"] == s["released"] for s in stats.values()), stats
    assert not own.live_objects()


def test_a_shader_error_leaks_no_shadow_map(ctx: RenderContext, tmp_path) -> None:
    import shutil

    from game.render.context import DEFAULT_SHADER_DIR
    from game.render.shaders import ShaderError

    shaders = tmp_path / "shaders"
    shutil.copytree(DEFAULT_SHADER_DIR, shaders)
    (shaders / "shadow_lit.frag").write_text("#version 330 core\nvoid main() { not glsl; }\n")
    own = RenderContext(shader_dir=shaders, screen_size=ctx.screen.size)
    with pytest.raises(ShaderError, match="shadow_lit.frag"):
        ShadowEffect(own, {"map_size": 256})
    assert own.stats()["texture"]["created"] >= 1  # the map was made before the failing compile
    assert not own.live_objects()


def _sphere_item(mesh, position, radius: float = 0.7) -> DrawItem:
    item = _item(mesh, math3d.translate(*position), static=False)
    item.bounds = np.array([np.subtract(position, radius), np.add(position, radius)])
    return item


@pytest.mark.parametrize("update", ["blit", "copy"])
def test_a_moving_caster_restores_only_its_rectangle_and_leaves_no_trail(ctx: RenderContext, stage, target,
                                                                         update: str) -> None:
    """A bounded caster moved frame by frame: each frame's map equals one redrawn from scratch (nothing left
    where it was), while far fewer texels than the whole map are copied back."""
    effect = ShadowEffect(ctx, {"map_size": 512, "filter": "bilinear", "dynamic_update": update})
    fresh = ShadowEffect(ctx, {"map_size": 512, "filter": "bilinear", "dynamic_update": "redraw"})
    static = [_item(stage["ground"]), _item(stage["box"], math3d.translate(1.0, 1.5, 0))]
    view = _view(SIDE_LIGHT)
    try:
        for k, x in enumerate((-1.5, -0.5, 0.5, -1.0)):
            mover = _sphere_item(stage["sphere"], (x, 1.2, 0.3 * k))
            _frame(effect, [*static, mover], view, target)
            _frame(fresh, [*static, mover], view, target)
            assert np.array_equal(effect.shadow_map.texture.read(), fresh.shadow_map.texture.read()), k
            if k:  # the first frame copies the whole map; later ones the old and new rectangles only
                assert 0 < effect.shadow_map.restored_texels < 512 * 512 // 4
    finally:
        effect.release()
        fresh.release()


def test_a_static_redraw_without_movers_restores_the_whole_map_at_the_next_mover(ctx: RenderContext, stage,
                                                                                  target) -> None:
    """The static map redrawn (here: the static set changed) on a frame with no moving caster: the next mover's
    frame copies the whole new static map, not only the mover's rectangles."""
    effect = ShadowEffect(ctx, {"map_size": 512, "filter": "bilinear"})
    fresh = ShadowEffect(ctx, {"map_size": 512, "filter": "bilinear", "dynamic_update": "redraw"})
    ground, box = _item(stage["ground"]), _item(stage["box"], math3d.translate(1.0, 1.5, 0))
    view = _view(SIDE_LIGHT)
    try:
        _frame(effect, [ground, box, _sphere_item(stage["sphere"], (-1.5, 1.2, 0.0))], view, target)
        _frame(effect, [ground], view, target)  # the box is gone: a new static map, no mover
        mover = _sphere_item(stage["sphere"], (-1.0, 1.2, 0.3))
        _frame(effect, [ground, mover], view, target)
        _frame(fresh, [ground, mover], view, target)
        assert effect.shadow_map.restored_texels == 512 * 512
        assert np.array_equal(effect.shadow_map.texture.read(), fresh.shadow_map.texture.read())
    finally:
        effect.release()
        fresh.release()


def test_an_unbounded_caster_restores_the_whole_map(ctx: RenderContext, stage, target) -> None:
    effect = ShadowEffect(ctx, {"map_size": 256, "filter": "bilinear"})
    static = [_item(stage["ground"])]
    try:
        for x in (-1.0, 1.0):
            _frame(effect, [*static, _item(stage["sphere"], math3d.translate(x, 1.2, 0), static=False)],
                   _view(SIDE_LIGHT), target)
            assert effect.shadow_map.restored_texels == 256 * 256
    finally:
        effect.release()
