"""The toon effect against a numpy reference, its outlines, degenerate input, passes and GL ownership.

Accuracy: spheres and planes are ray-cast per pixel in numpy (analytic geometry, the lighting.glsl
equations, the same NEAREST ramp lookup as the GPU) and compared within 2/255. Band edges: the GPU
renders a tessellated sphere in float32, so a pixel whose light terms lie within BAND_EPS of a band
boundary may land in either band. Such pixels are not excluded: they must match one of the colours the
reference gives at the terms +-BAND_EPS, and the test counts them. The 99.5 % is over every pixel the
analytic surface covers (background pixels never count).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pytest
import trimesh
from OpenGL import GL

from game.bench.references import Surface, hit_plane, hit_sphere, reference_light, toon_agreement
from game.render import math3d
from game.render.context import RenderContext
from game.render.effects.base import DrawItem, Material, SceneView, SpotLight
from game.render.effects.toon import ToonEffect, hull_normals, light_uniforms
from game.render.ramps import RampError, band_ramp, diffuse_ramp, save_ramp, specular_ramp
from game.render.textures import Framebuffer
from tests.gl.golden import assert_matches_golden

SIZE = (256, 256)
BACKGROUND = (0.5, 0.6, 0.7, 1.0)
TOLERANCE = 2.0 / 255.0
BAND_EPS = 0.005  # on N.L, R.V and the spot factor (with 0 the spheres still match 99.7 %)
BASE = np.array([0.9, 0.45, 0.2, 1.0])
SPECULAR = np.array([0.5, 0.5, 0.5])
SHININESS = 24.0
FOV = 40.0  # every view here


class Scene(NamedTuple):
    items: list[DrawItem]
    view: SceneView


def _target(ctx: RenderContext, size: tuple[int, int] = SIZE, dtype: str = "u1") -> Framebuffer:
    color = ctx.texture2d(size, 4, dtype, filter="nearest")
    return ctx.framebuffer([color], ctx.renderbuffer(size, "depth24"))


def _mesh(ctx: RenderContext, tm: trimesh.Trimesh, normals: np.ndarray | None = None):
    return ctx.mesh({"in_position": tm.vertices, "in_normal": tm.vertex_normals if normals is None else normals},
                    tm.faces, label="test")


def _quad(ctx: RenderContext, half: float):
    """A square in the y = 0 plane facing +y (a plane the reference can ray-cast exactly)."""
    corners = np.array([[-half, 0, -half], [half, 0, -half], [half, 0, half], [-half, 0, half]], float)
    normals = np.tile([0.0, 1.0, 0.0], (4, 1))
    return ctx.mesh({"in_position": corners, "in_normal": normals}, np.array([[0, 2, 1], [0, 3, 2]]), label="quad")


def _view(eye, target, light: SpotLight, size=SIZE, fov: float = FOV) -> SceneView:
    eye = np.asarray(eye, float)
    return SceneView(view=math3d.look_at(eye, np.asarray(target, float)),
                     proj=math3d.perspective(fov, size[0] / size[1], 0.5, 50.0),
                     camera_position=eye, size=size, time=0.0, light=light)


def _render(ctx: RenderContext, effect: ToonEffect, scene: Scene, target: Framebuffer,
            components: int = 3, dtype: str = "u1") -> tuple[np.ndarray, list[str]]:
    target.clear(BACKGROUND)
    passes = effect.render(scene.items, scene.view)
    return target.read(components, dtype), passes


# ---- the numpy reference (game.bench.references) ------------------------------------------------------

SURFACE = Surface(BASE[:3], SPECULAR, SHININESS)


def _hit_sphere(view: SceneView, center, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return hit_sphere(view, np.asarray(center, float), radius, FOV)


def _hit_plane(view: SceneView, half: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return hit_plane(view, half, FOV)


def _compare(image: np.ndarray, p, n, hit, view: SceneView, ramps) -> tuple[float, int, int]:
    """(fraction of covered pixels that match, covered count, band-edge count)."""
    agreement = toon_agreement(image, p, n, hit, view, ramps, SURFACE, TOLERANCE, BAND_EPS)
    return agreement.fraction, agreement.covered, agreement.band_edge


def test_light_uniforms_are_in_eye_space() -> None:
    view = math3d.look_at(np.array([1.0, 2.0, 5.0]), np.zeros(3))
    got, expected = light_uniforms(LIGHT, view), reference_light(LIGHT, view)
    assert got.keys() == expected.keys()
    for key, value in expected.items():
        assert np.allclose(got[key], value), key


# ---- accuracy ------------------------------------------------------------------------------------------

LIGHT = SpotLight(position=np.array([2.0, 3.0, 3.5]), target=np.array([0.0, 0.0, 0.0]), inner_deg=14.0,
                  outer_deg=22.0, color=np.array([1.0, 0.95, 0.9]), ambient=np.array([0.15, 0.15, 0.2]))


@pytest.mark.parametrize("bands", [2, 3, 5])
def test_sphere_matches_numpy_reference(ctx: RenderContext, bands: int) -> None:
    ramps = (diffuse_ramp(bands), specular_ramp(2))
    effect = ToonEffect(ctx, {"diffuse_ramp": ramps[0], "specular_ramp": ramps[1], "outline_width_px": 0.0})
    material = Material(BASE, SPECULAR, SHININESS)
    sphere = _mesh(ctx, trimesh.creation.icosphere(subdivisions=4, radius=1.0))
    view = _view([0.0, 0.3, 4.0], [0.0, 0.0, 0.0], LIGHT)
    image, passes = _render(ctx, effect, Scene([DrawItem(sphere, np.eye(4), material)], view), _target(ctx))
    assert passes == ["toon"]
    fraction, covered, edge = _compare(image, *_hit_sphere(view, np.zeros(3), 1.0), view, ramps)
    print(f"sphere {bands} bands: {fraction:.4%} of {covered} covered pixels match; {edge} on band edges")
    assert covered > 10000
    assert fraction >= 0.995
    assert edge < 0.1 * covered


def test_plane_matches_numpy_reference(ctx: RenderContext) -> None:
    ramps = (diffuse_ramp(4), specular_ramp(3))
    effect = ToonEffect(ctx, {"diffuse_ramp": ramps[0], "specular_ramp": ramps[1], "outline_width_px": 0.0})
    light = SpotLight(position=np.array([0.5, 2.5, 0.5]), target=np.array([0.0, 0.0, 0.0]), inner_deg=25.0,
                      outer_deg=40.0)
    view = _view([0.0, 2.5, 4.0], [0.0, 0.0, 0.0], light)
    item = DrawItem(_quad(ctx, 2.5), np.eye(4), Material(BASE, SPECULAR, SHININESS))
    image, _ = _render(ctx, effect, Scene([item], view), _target(ctx))
    fraction, covered, edge = _compare(image, *_hit_plane(view, 2.5), view, ramps)
    print(f"plane: {fraction:.4%} of {covered} covered pixels match; {edge} on band edges")
    assert covered > 20000
    assert fraction >= 0.995


def test_no_highlight_on_a_dark_band(ctx: RenderContext) -> None:
    """A mirror-like view of a plane lit at 25 degrees: the highlight shows only if the diffuse band is lit."""
    light = SpotLight(position=np.array([0.0, 2.0, -4.3]), target=np.zeros(3), inner_deg=30.0, outer_deg=40.0,
                      ambient=np.array([0.2, 0.2, 0.2]))
    view = _view([0.0, 2.0, 4.3], [0.0, 0.0, 0.0], light)  # the light's mirror image: R.V = 1 at the centre
    item = DrawItem(_quad(ctx, 1.2), np.eye(4), Material(BASE, SPECULAR, SHININESS))
    background = np.round(np.array(BACKGROUND[:3]) * 255)
    ambient = np.round(light.ambient * BASE[:3] * 255)
    images = {}
    for name, first_band in (("dark", 0.0), ("lit", 0.4)):  # N.L <= 0.58 here: always the ramp's first band
        ramps = {"diffuse_ramp": band_ramp([first_band, 1.0], [0.6]), "specular_ramp": specular_ramp(2)}
        image, _ = _render(ctx, ToonEffect(ctx, {**ramps, "outline_width_px": 0.0}), Scene([item], view),
                           _target(ctx))
        images[name] = image.astype(int)
    plane = np.any(images["dark"] != background, axis=-1)
    assert plane.sum() > 3000
    print(f"dark band: max deviation from ambient {np.abs(images['dark'][plane] - ambient).max()}/255; "
          f"lit band: {np.sum(images['lit'][plane].min(-1) > 120)} highlight pixels")
    assert np.sum(images["lit"][plane].min(-1) > 120) > 200, "the control shows a (white) highlight"
    assert np.abs(images["dark"][plane] - ambient).max() <= 2, "a dark band carries no highlight"


# ---- outlines ------------------------------------------------------------------------------------------

def _outline_ring(ctx: RenderContext, effect: ToonEffect, distance: float, size: tuple[int, int]):
    """Render a unit sphere face-on with and without its outline: (ink mask, sphere mask, both images)."""
    sphere = _mesh(ctx, trimesh.creation.icosphere(subdivisions=4, radius=1.0))
    view = _view([0.0, 0.0, distance], [0.0, 0.0, 0.0], LIGHT, size=size)
    target = _target(ctx, size)
    material = Material(BASE, SPECULAR, SHININESS)
    plain, _ = _render(ctx, effect, Scene([DrawItem(sphere, np.eye(4), material, outline=False)], view), target)
    inked, passes = _render(ctx, effect, Scene([DrawItem(sphere, np.eye(4), material)], view), target)
    assert passes == ["toon", "outline"]
    background = np.round(np.array(BACKGROUND[:3]) * 255).astype(np.uint8)
    sphere_mask = np.any(plain != background, axis=-1)
    ink = np.any(inked != plain, axis=-1)
    return ink, sphere_mask, plain, inked


@pytest.mark.parametrize("width_px", [2.0, 4.0])
def test_outline_width_is_constant_in_pixels(ctx: RenderContext, width_px: float) -> None:
    effect = ToonEffect(ctx, {"outline_width_px": width_px})
    widths = []
    for distance, size in ((4.0, (256, 256)), (8.0, (256, 256)), (4.0, (160, 120)), (8.0, (160, 120))):
        ink, sphere_mask, plain, inked = _outline_ring(ctx, effect, distance, size)
        assert np.all(inked[ink] == 0), "outline pixels must be pure black"
        assert np.array_equal(inked[sphere_mask], plain[sphere_mask]), "ink covers the sphere's interior"
        # the ring around a disc of radius r: area = pi ((r + w)^2 - r^2)
        radius = math.sqrt(sphere_mask.sum() / math.pi)
        width = math.sqrt(radius * radius + ink.sum() / math.pi) - radius
        # every ink pixel lies within the ring: none further out than the width (+1 px)
        rows, cols = np.nonzero(ink)
        centre = ((size[1] - 1) / 2.0, (size[0] - 1) / 2.0)
        reach = np.hypot(rows - centre[0], cols - centre[1]).max() - radius
        print(f"distance {distance}, {size}: disc radius {radius:.1f} px, outline {width:.2f} px, "
              f"reach {reach:.2f} px")
        assert abs(width - width_px) <= 1.0
        assert reach <= width_px + 1.0
        widths.append(width)
    assert max(widths) - min(widths) <= 1.0


def test_outline_color_and_disabled_outlines(ctx: RenderContext) -> None:
    red = ToonEffect(ctx, {"outline_color": "#ff0000", "outline_width_px": 3.0})
    ink, _, _, inked = _outline_ring(ctx, red, 4.0, SIZE)
    assert ink.sum() > 500
    assert np.all(inked[ink] == [255, 0, 0])
    off = ToonEffect(ctx, {"outline_width_px": 0})
    sphere = _mesh(ctx, trimesh.creation.icosphere(subdivisions=2))
    view = _view([0.0, 0.0, 4.0], [0.0, 0.0, 0.0], LIGHT)
    _, passes = _render(ctx, off, Scene([DrawItem(sphere, np.eye(4), Material())], view), _target(ctx))
    assert passes == ["toon"]


def test_hard_edged_box_gets_a_closed_outline(ctx: RenderContext) -> None:
    from scipy.ndimage import binary_dilation

    tm = trimesh.creation.box((1.4, 1.4, 1.4))
    tm.unmerge_vertices()  # one vertex per face corner: flat face normals, as glTF/OBJ exports give
    box = _mesh(ctx, tm)
    model = math3d.rotate_y(0.6) @ np.array([[1, 0, 0, 0], [0, 0.9, -0.44, 0], [0, 0.44, 0.9, 0], [0, 0, 0, 1.0]])
    view = _view([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], LIGHT)
    effect = ToonEffect(ctx, {"outline_width_px": 3.0})
    target = _target(ctx)
    material = Material(BASE, SPECULAR, SHININESS)
    plain, _ = _render(ctx, effect, Scene([DrawItem(box, model, material, outline=False)], view), target)
    inked, _ = _render(ctx, effect, Scene([DrawItem(box, model, material)], view), target)
    mask = np.any(plain != np.round(np.array(BACKGROUND[:3]) * 255), axis=-1)
    ink = np.any(inked != plain, axis=-1)
    ring = binary_dilation(mask, iterations=2) & ~mask
    print(f"hard-edged box: {ink[ring].mean():.2%} of the 2-px ring around the silhouette is inked")
    assert ink[ring].mean() >= 0.98
    assert np.all(inked[ink] == 0) and np.array_equal(inked[mask], plain[mask])


def test_hull_normals_average_split_vertices() -> None:
    positions = np.array([[0, 0, 0], [0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 0, 0]], float)
    normals = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 0], [0, 0, 1], [0, 0, -1]], float)
    hull = hull_normals(positions, normals)
    assert np.allclose(hull[0], [math.sqrt(0.5), math.sqrt(0.5), 0]) and np.allclose(hull[0], hull[1])
    assert np.array_equal(hull[2:], np.zeros((3, 3))), "zero and cancelling normals stay zero, not NaN"


# ---- degenerate input ----------------------------------------------------------------------------------

def test_zero_normals_give_no_nan(ctx: RenderContext) -> None:
    tm = trimesh.creation.icosphere(subdivisions=3)
    normals = tm.vertex_normals.copy()
    normals[::3] = 0.0  # a third of the vertices have no normal
    items = [DrawItem(_mesh(ctx, tm, normals), math3d.translate(-1.1, 0, 0), Material(BASE, SPECULAR, 200.0)),
             DrawItem(_mesh(ctx, tm, np.zeros_like(normals)), math3d.translate(1.1, 0, 0), Material()),
             DrawItem(_mesh(ctx, tm), math3d.scale(0.0, 1.0, 1.0), Material())]  # a singular model matrix
    view = _view([0.0, 0.5, 5.0], [0.0, 0.0, 0.0], LIGHT)
    effect = ToonEffect(ctx, {"edges": True, "outline_width_px": 3.0})
    image, passes = _render(ctx, effect, Scene(items, view), _target(ctx, dtype="f4"), components=4, dtype="f4")
    assert passes == ["toon", "outline", "edges"]
    assert np.isfinite(image).all()
    assert np.any(np.abs(image - BACKGROUND).max(-1) > 0.05), "nothing was drawn"


# ---- passes, resources, params -------------------------------------------------------------------------

def _new_objects(ctx: RenderContext, before: set) -> list:
    return [obj for obj in ctx.live_objects() if obj not in before]


def test_passes_and_no_shadow_map(ctx: RenderContext) -> None:
    sphere = _mesh(ctx, trimesh.creation.icosphere(subdivisions=2))
    floor = _quad(ctx, 3.0)
    items = [DrawItem(sphere, np.eye(4), Material()), DrawItem(floor, math3d.translate(0, -1, 0), Material(),
                                                               outline=False)]
    view = _view([0.0, 1.0, 5.0], [0.0, 0.0, 0.0], LIGHT)
    target = _target(ctx)
    before = set(ctx.live_objects())
    effect = ToonEffect(ctx, {})
    assert ToonEffect.name == "toon" and effect.passes == ("toon", "outline")
    made = _new_objects(ctx, before)
    assert sorted(obj.kind for obj in made) == ["program", "program", "texture", "texture"]
    assert all(obj.target == GL.GL_TEXTURE_1D for obj in made if obj.kind == "texture")
    ctx.begin_frame()
    _, passes = _render(ctx, effect, Scene(items, view), target)
    assert passes == ["toon", "outline"]
    # one draw per item in the toon pass, one per outlined item: no depth pass from the light
    assert ctx.frame_stats()["draw_calls"] == 3
    assert all(obj.kind == "vertex_array" for obj in _new_objects(ctx, before) if obj not in made)
    effect.release()
    left = _new_objects(ctx, before)
    assert all(obj.kind == "vertex_array" and obj.label in ("test:vao", "quad:vao") for obj in left)

    with_edges = ToonEffect(ctx, {"edges": True})
    assert with_edges.passes == ("toon", "outline", "edges")
    _, passes = _render(ctx, with_edges, Scene(items, view), target)
    assert passes == ["toon", "outline", "edges"]
    textures = [obj for obj in _new_objects(ctx, before) if obj.kind == "texture"]
    assert textures and not any(texture.depth for texture in textures), "a toon stage has no depth texture"
    with_edges.release()
    assert all(obj.kind == "vertex_array" for obj in _new_objects(ctx, before))
    assert not ctx.errors()


def test_ramp_textures_are_nearest_and_clamped(ctx: RenderContext, tmp_path) -> None:
    path = tmp_path / "ramp.png"
    save_ramp(path, diffuse_ramp(5))
    effect = ToonEffect(ctx, {"diffuse_ramp": str(path), "specular_ramp": specular_ramp(3)})
    for texture, expected in ((effect.diffuse_texture, diffuse_ramp(5)), (effect.specular_texture,
                                                                           specular_ramp(3))):
        assert np.array_equal(texture.read(), expected)
        texture.use(0)
        for parameter, value in ((GL.GL_TEXTURE_MIN_FILTER, GL.GL_NEAREST), (GL.GL_TEXTURE_MAG_FILTER, GL.GL_NEAREST),
                                 (GL.GL_TEXTURE_WRAP_S, GL.GL_CLAMP_TO_EDGE)):
            assert int(GL.glGetTexParameteriv(GL.GL_TEXTURE_1D, parameter)) == value


@pytest.mark.parametrize(("params", "message"), [
    ({"outline_witdh_px": 2.0}, "unknown params"),
    ({"outline_width_px": -1.0}, "outline_width_px"),
    ({"outline_width_px": "2"}, "outline_width_px"),
    ({"edges": "yes"}, "edges"),
    ({"outline_color": (0.0, 2.0, 0.0)}, "outline_color"),
    ({"outline_color": "#12345"}, "outline_color"),
    ({"diffuse_ramp": 7}, "ramp"),
    ({"specular_ramp": np.zeros((8, 3), np.uint8)}, "shape"),
])
def test_bad_params_give_one_clear_error(ctx: RenderContext, params: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ToonEffect(ctx, params)


def test_bad_ramp_file_names_the_file(ctx: RenderContext, tmp_path) -> None:
    missing = tmp_path / "nope.png"
    with pytest.raises(RampError, match="nope.png: ramp file not found"):
        ToonEffect(ctx, {"diffuse_ramp": missing})
    broken = tmp_path / "broken.png"
    broken.write_bytes(b"not a png at all")
    with pytest.raises(RampError, match="broken.png: not a readable image"):
        ToonEffect(ctx, {"specular_ramp": str(broken)})


# ---- the optional edge pass ----------------------------------------------------------------------------

def test_edge_pass_inks_creases_not_smooth_or_unoutlined_surfaces(ctx: RenderContext) -> None:
    from scipy.ndimage import binary_erosion

    box = _mesh(ctx, trimesh.creation.box((1.2, 1.2, 1.2)))  # shared corner vertices: smooth normals
    sphere = _mesh(ctx, trimesh.creation.icosphere(subdivisions=3, radius=0.7))
    green = Material(np.array([0.1, 0.8, 0.2, 1.0]))
    orange = Material(np.array([0.9, 0.4, 0.1, 1.0]))
    items = [DrawItem(box, math3d.translate(0.9, 0.0, 0.0) @ math3d.rotate_y(0.6), orange),
             DrawItem(sphere, math3d.translate(-1.0, 0.0, 0.0), orange),
             DrawItem(_quad(ctx, 4.0), math3d.translate(0.0, -0.7, 0.0), green, outline=False)]
    view = _view([0.0, 1.8, 4.5], [0.0, 0.0, 0.0], LIGHT)
    target = _target(ctx)
    plain, _ = _render(ctx, ToonEffect(ctx, {"outline_width_px": 0.0}), Scene(items, view), target)
    edged, passes = _render(ctx, ToonEffect(ctx, {"outline_width_px": 0.0, "edges": True}), Scene(items, view),
                            target)
    assert passes == ["toon", "edges"]
    ink = np.any(edged != plain, axis=-1)
    assert np.all(edged[ink] == 0)
    floor = plain[..., 1].astype(int) > plain[..., 0].astype(int)  # green pixels
    assert not np.any(ink & floor), "the floor has no outline, so it takes no ink"
    # object masks from the columns: the sphere is left of the image centre, the box right of it
    objects = np.any(plain != np.round(np.array(BACKGROUND[:3]) * 255), axis=-1) & ~floor
    interior = binary_erosion(objects, iterations=3)
    left = np.zeros_like(interior)
    left[:, : SIZE[0] // 2] = True
    assert not np.any(ink & interior & left), "the smooth sphere has no creases"
    assert np.sum(ink & interior & ~left) > 40, "the box's creases are inked"


# ---- golden image --------------------------------------------------------------------------------------

def test_toon_golden_image(ctx: RenderContext) -> None:
    torus = trimesh.creation.torus(major_radius=0.6, minor_radius=0.25, major_sections=48, minor_sections=24)
    box = trimesh.creation.box((0.9, 0.9, 0.9))
    box.unmerge_vertices()  # flat faces; the outline uses its averaged hull
    lying = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
    items = [DrawItem(_mesh(ctx, trimesh.creation.icosphere(subdivisions=3, radius=0.7)),
                      math3d.translate(-1.5, 0.7, 0.0), Material(np.array([0.9, 0.3, 0.2, 1.0]))),
             DrawItem(_mesh(ctx, torus), math3d.translate(0.0, 0.6, 0.0) @ lying,
                      Material(np.array([0.2, 0.7, 0.3, 1.0]))),
             DrawItem(_mesh(ctx, box),
                      math3d.translate(1.5, 0.45, 0.0) @ math3d.rotate_y(0.6), Material(np.array([0.3, 0.4, 0.9, 1]))),
             DrawItem(_quad(ctx, 4.0), np.eye(4), Material(np.array([0.7, 0.7, 0.7, 1.0])), outline=False)]
    light = SpotLight(position=np.array([0.0, 5.0, 2.5]), target=np.zeros(3), inner_deg=24.0, outer_deg=32.0)
    view = _view([0.0, 2.6, 6.8], [0.0, 0.4, 0.0], light)
    image, _ = _render(ctx, ToonEffect(ctx, {"edges": True}), Scene(items, view), _target(ctx))
    # hard band and ink edges may flip on another driver: allow 0.5 % of the pixels off by more than 8/255
    assert_matches_golden(image, "toon_scene", tol=8, max_fail=0.005)
