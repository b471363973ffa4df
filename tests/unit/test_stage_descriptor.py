"""Stage TOML files: parsing, defaults, bad values, paths kept inside the asset root, the registry."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from game.stages import EFFECT_NAMES, StageError, find_stage, load_stage, scan_stages
from game.stages.registry import BUNDLED_STAGES, stage_counts

FULL = """
name = "club"
title = "The Club"
effect = "shadow"

[[models]]
path = "models/box.glb"
translate = [1.0, 0.0, -2.0]
rotate_y_deg = 90
scale = 2
casts_shadow = false

[[models]]
path = "models/box.glb"
scale = [1, 2, 3]
static = false
outline = false

[light]
position = [0, 8, 2]
target = [0, 0, 0]
color = [1.0, 0.9, 0.8]
inner_deg = 20
outer_deg = 30
ambient = 0.1

[camera]
position = [0, 2, 6]
target = [0, 1, 0]
fov = 50
near = 0.2
far = 150
orbit_deg_per_s = 90

[sky]
kind = "gradient"
top = [0.1, 0.2, 0.5]
horizon = [0.8, 0.8, 0.9]
bottom = [0.2, 0.2, 0.2]
clouds = { coverage = 0.5, scale = 30 }
resolution = 0.25

[effect_params]
map_size = 1024
filter = "pcss"
"""

MINIMAL = '[[models]]\npath = "models/box.glb"\n'


@pytest.fixture
def assets(tmp_path: Path) -> Path:
    """An asset root with stages/ and models/box.glb."""
    (tmp_path / "stages").mkdir()
    (tmp_path / "models").mkdir()
    trimesh.creation.box().export(str(tmp_path / "models" / "box.glb"))
    return tmp_path


def write(assets: Path, text: str, name: str = "club") -> Path:
    path = assets / "stages" / f"{name}.toml"
    path.write_text(text)
    return path


def test_full_stage(assets: Path) -> None:
    stage = load_stage(write(assets, FULL))
    assert (stage.name, stage.title, stage.effect) == ("club", "The Club", "shadow")
    assert stage.root == assets.resolve()
    first, second = stage.models
    assert first.path == (assets / "models" / "box.glb").resolve()
    assert (first.translate, first.rotate_y_deg, first.scale) == ((1.0, 0.0, -2.0), 90.0, (2.0, 2.0, 2.0))
    assert (first.static, first.outline, first.casts_shadow) == (True, True, False)
    assert (second.scale, second.static, second.outline) == ((1.0, 2.0, 3.0), False, False)
    # world = translate @ rotate_y(90) @ scale(2): +x maps to -z, doubled, then moved
    np.testing.assert_allclose(first.matrix() @ [1, 0, 0, 1], [1, 0, -4, 1], atol=1e-12)
    assert stage.light.ambient == (0.1, 0.1, 0.1) and stage.light.inner_deg == 20.0
    assert stage.camera.fov == 50.0 and stage.camera.orbit_deg_per_s == 90.0
    assert stage.sky.clouds is not None and stage.sky.clouds.coverage == 0.5 and stage.sky.clouds.scale == 30.0
    assert stage.sky.resolution == 0.25
    params = stage.effect_params
    assert params["map_size"] == 1024 and params["filter"] == "pcss"  # passed through as written


def test_effect_param_file_names_become_asset_paths(assets: Path) -> None:
    text = ('effect = "toon"\n' + MINIMAL
            + '[effect_params]\ndiffuse_ramp = "ramps/bands.png"\noutline_color = "#ff0000"\n')
    params = load_stage(write(assets, text, "inked")).effect_params
    assert params["diffuse_ramp"] == (assets / "ramps" / "bands.png").resolve()
    assert params["outline_color"] == "#ff0000"  # not a file name: kept as written


@pytest.mark.parametrize(("effect", "params", "says"), [
    ("shadow", 'filter = "bilnear"', "filter must be one of ('none', 'bilinear', 'gauss3', 'poisson', 'pcss')"),
    ("shadow", "shadow_size = 1024", "unknown parameter(s) shadow_size; known: map_size, filter"),
    ("shadow", "map_size = 1000", "map_size must be one of (256, 512, 1024, 2048, 4096)"),
    ("shadow", "bias_slope = -1", "bias_slope must be a finite number >= 0"),
    ("shadow", "normal_offset = " + "9" * 400, "normal_offset must be a finite number >= 0"),
    ("toon", "outline_width_px = 100", "outline_width_px must be in [0, 64]"),
    ("toon", "edge = true", "unknown params edge"),
    ("phong", "filter = \"none\"", "phong effect: takes no parameters, got filter"),
])
def test_bad_effect_params_are_refused_when_the_stage_loads(assets: Path, effect: str, params: str,
                                                           says: str) -> None:
    path = write(assets, f'effect = "{effect}"\n' + MINIMAL + f"[effect_params]\n{params}\n", "typo")
    with pytest.raises(StageError) as err:
        load_stage(path)
    line = str(err.value)
    assert line.startswith(f"{path}: [effect_params] ") and says in line and "\n" not in line


def test_minimal_stage_defaults(assets: Path) -> None:
    stage = load_stage(write(assets, MINIMAL, "tiny"))
    assert (stage.name, stage.title, stage.effect) == ("tiny", "tiny", "phong")
    assert stage.sky.kind == "gradient" and stage.sky.clouds is None and stage.sky.resolution == 0.5
    assert stage.light.outer_deg >= stage.light.inner_deg and stage.effect_params == {}
    position, target = stage.camera.pose(123.0)
    np.testing.assert_allclose(position, stage.camera.position)  # no orbit: the camera stands still


def test_screen_x_frames_the_target_for_one_and_two_players(assets: Path) -> None:
    """The lens shift puts the camera's target at screen_x of the frame's width; two players on a frame narrower
    than 16:9 also zoom out by the ratio of the aspects."""
    from game.stages.stage import FRAMED_ASPECT

    assert load_stage(write(assets, MINIMAL, "plain")).camera.lens(2) == (0.0, 1.0)  # default: centred, no zoom
    camera = load_stage(write(assets, MINIMAL + "[camera]\nscreen_x = [0.7, 0.45]\n")).camera
    assert camera.screen_x == (0.7, 0.45)
    shift, zoom = camera.lens(1, 4 / 3)
    assert math.isclose(shift, 0.4) and zoom == 1.0  # one player: never zoomed
    shift, zoom = camera.lens(2, FRAMED_ASPECT)
    assert math.isclose(shift, -0.1) and zoom == 1.0
    assert math.isclose(camera.lens(2, 4 / 3)[1], 0.75) and camera.lens(2, 21 / 9)[1] == 1.0


def test_orbit_is_a_pure_function_of_time(assets: Path) -> None:
    camera = load_stage(write(assets, FULL)).camera
    start, target = camera.pose(0.0)
    quarter, _ = camera.pose(1.0)  # 90 degrees a second
    np.testing.assert_allclose(start, [0, 2, 6])
    np.testing.assert_allclose(quarter, [6, 2, 0], atol=1e-12)  # turned about the vertical through the target
    np.testing.assert_allclose(target, [0, 1, 0])
    np.testing.assert_array_equal(camera.pose(1.0)[0], quarter)


def test_camera_path_passes_through_its_keys(assets: Path) -> None:
    keys = ('path = [{t = 0, position = [0, 1, 5], target = [0, 1, 0]}, {t = 2, position = [5, 1, 0]}, '
            '{t = 4, position = [0, 1, -5]}, {t = 6, position = [0, 1, 5], target = [0, 1, 0]}]')
    stage = load_stage(write(assets, MINIMAL + f"[camera]\n{keys}\nloop = true\n"))
    camera = stage.camera
    for t, expected in ((0, [0, 1, 5]), (2, [5, 1, 0]), (4, [0, 1, -5]), (8, [5, 1, 0])):  # 8 wraps to 2
        np.testing.assert_allclose(camera.pose(t)[0], expected, atol=1e-12)
    np.testing.assert_allclose(camera.pose(3)[1], [0, 1, 0])  # a key without target keeps the last one
    mid = camera.pose(1.0)[0]
    assert np.isfinite(mid).all() and 0 < mid[0] < 5 and 0 < mid[2] < 5
    open_path = load_stage(write(assets, MINIMAL + f"[camera]\n{keys}\n", "open")).camera
    np.testing.assert_allclose(open_path.pose(-3)[0], [0, 1, 5])  # clamped before the first key
    np.testing.assert_allclose(open_path.pose(99)[0], [0, 1, 5])  # and after the last


@pytest.mark.parametrize("extra, message", [
    ('effect = "cartoon"', "effect 'cartoon' is not one of phong, toon, shadow"),
    ("[camera]\nfov = 0", r"camera.fov must be in \[1, 170\], got 0"),
    ("[camera]\nnear = 5.0\nfar = 1.0", r"camera.far \(1\) must be greater than camera.near \(5\)"),
    ("[camera]\norbit_deg_per_s = 5\npath = []", "either orbit_deg_per_s or path"),
    ("[camera]\npath = [{t = 1, position = [0, 0, 0]}, {t = 1, position = [1, 0, 0]}]", "increase strictly"),
    ("[camera]\nloop = true\npath = [{t = 0, position = [0, 0, 0]}, {t = 1, position = [1, 0, 0]}]",
     "last path key must repeat the first"),
    ("[light]\ninner_deg = 40\nouter_deg = 30", r"light.inner_deg \(40\) must not exceed outer_deg \(30\)"),
    ("[light]\nposition = [0, 1]", "light.position must be a list of 3 numbers"),
    ("[light]\ncolor = [1, -1, 1]", r"light.color must be >= 0, got -1"),
    ("[light]\nposition = [1, 1, 1]\ntarget = [1, 1, 1]", "light.target must differ"),
    ("[camera]\nposition = [0, 1, 0]\ntarget = [0, 1, 0]", "camera.target must differ"),
    ("[light]\npozition = [0, 1, 0]", r"unknown key\(s\) pozition in \[light\]"),
    ('[sky]\nkind = "cubemap"', "sky.kind 'cubemap' is not one of gradient, none"),
    ("[sky]\nclouds = { coverage = 2 }", r"sky.clouds.coverage must be in \[0, 1\]"),
    ("[sky]\nresolution = 0.01", r"sky.resolution must be in \[0.125, 1\]"),
    ("[sky]\nresolution = 2", r"sky.resolution must be in \[0.125, 1\]"),
    ("effect_params = 3", r"\[effect_params\] must be a table"),
    ('name = "Bad Name"', "name 'Bad Name' must be lowercase"),
    ("[camera]\nscreen_x = [0.6]", r"camera.screen_x \(one player, two\) must be a list of 2 numbers"),
    ("[camera]\nscreen_x = [0.6, 1.2]", r"camera.screen_x \(one player, two\) must be in \[0, 1\], got 1.2"),
    ("colour = 1", r"unknown key\(s\) colour in the stage file"),
])
def test_bad_values(assets: Path, extra: str, message: str) -> None:
    head, _, tables = extra.partition("[")
    text = f"{head}\n{MINIMAL}" + (f"[{tables}\n" if tables else "")
    path = write(assets, text)
    with pytest.raises(StageError, match=message) as info:
        load_stage(path)
    assert str(info.value).startswith(f"{path}: ")


@pytest.mark.parametrize("models, message", [
    ("", "needs at least one"),
    ('[[models]]\npath = "models/none.glb"', "model file not found"),
    ('[[models]]\npath = "models/box.fbx"', "unsupported format"),
    ('[[models]]\npath = "models/box.glb"\nscale = 0', "scale must not be zero"),
    ('[[models]]\npath = "models/box.glb"\nscale = nan', "scale must be a finite number"),
    ('[[models]]\npath = "models/box.glb"\nstatic = "yes"', "static must be true or false"),
    ('[[models]]\ntranslate = [0, 0, 0]', r"models\[0\] has no path"),
])
def test_bad_models(assets: Path, models: str, message: str) -> None:
    with pytest.raises(StageError, match=message):
        load_stage(write(assets, models + "\n"))


def test_not_toml(assets: Path) -> None:
    with pytest.raises(StageError, match=r"club\.toml: not valid TOML"):
        load_stage(write(assets, "name = [unclosed"))
    with pytest.raises(StageError, match="stage file not found"):
        load_stage(assets / "stages" / "nope.toml")


@pytest.mark.parametrize("path", ["../outside.glb", "models/../../outside.glb", "/etc/hostname",
                                  "C:/models/box.glb"])
def test_paths_may_not_leave_the_asset_root(assets: Path, path: str) -> None:
    trimesh.creation.box().export(str(assets.parent / "outside.glb"))
    with pytest.raises(StageError, match="(leads outside the stage's asset root|is absolute)"):
        load_stage(write(assets, f'[[models]]\npath = "{path}"\n'))


def test_symlink_out_of_the_root_is_refused(assets: Path, tmp_path_factory) -> None:
    elsewhere = tmp_path_factory.mktemp("elsewhere")
    trimesh.creation.box().export(str(elsewhere / "box.glb"))
    (assets / "models" / "link.glb").symlink_to(elsewhere / "box.glb")
    with pytest.raises(StageError, match="leads outside"):
        load_stage(write(assets, '[[models]]\npath = "models/link.glb"\n'))
    (assets / "models" / "inside.glb").symlink_to(assets / "models" / "box.glb")  # a link inside is fine
    assert load_stage(write(assets, '[[models]]\npath = "models/inside.glb"\n')).models[0].path.is_file()


def test_effect_param_paths_may_not_escape(assets: Path) -> None:
    with pytest.raises(StageError, match="'../secret.png' leads outside"):
        load_stage(write(assets, MINIMAL + '[effect_params]\nramp = "../secret.png"\n'))


def test_a_dotdot_that_stays_inside_is_fine(assets: Path) -> None:
    stage = load_stage(write(assets, '[[models]]\npath = "stages/../models/box.glb"\n'))
    assert stage.models[0].path == (assets / "models" / "box.glb").resolve()


def test_registry_lists_good_and_broken_stages(assets: Path) -> None:
    write(assets, FULL, "club")
    write(assets, MINIMAL, "alpha")
    write(assets, 'effect = "nope"\n' + MINIMAL, "broken")
    write(assets, 'name = "club"\n' + MINIMAL, "zz_duplicate")
    stages, broken = scan_stages([assets / "stages", assets / "missing"])
    assert [s.name for s in stages] == ["alpha", "club"]
    reasons = {item.path.name: item.reason for item in broken}
    assert reasons["broken.toml"].startswith("effect 'nope' is not one of")
    assert "stage name 'club' is already used by" in reasons["zz_duplicate.toml"]
    assert reasons["missing"] == "stage folder not found"
    assert find_stage("alpha", [assets / "stages"]).name == "alpha"
    with pytest.raises(StageError, match=r"no stage named 'gone' \(known: alpha, club\)"):
        find_stage("gone", [assets / "stages"])
    with pytest.raises(StageError, match=r"broken\.toml: effect 'nope'"):
        find_stage("broken", [assets / "stages"])
    vertices, triangles = stage_counts(find_stage("club", [assets / "stages"]))
    assert (vertices, triangles) == (2 * 8, 2 * 12)  # the box placed twice


def test_bundled_simple_stage() -> None:
    stages, broken = scan_stages([BUNDLED_STAGES])
    assert not broken
    simple = find_stage("simple")
    assert simple.effect == "phong" and simple in stages
    vertices, triangles = stage_counts(simple)
    assert vertices > 0 and triangles > 100


def test_effect_names_match_the_render_registry() -> None:
    from game.render.effects import effect_table  # pure Python: no GL import

    assert set(EFFECT_NAMES) == set(effect_table())


def test_pose_stays_finite_for_long_songs(assets: Path) -> None:
    camera = load_stage(write(assets, FULL)).camera
    position, _ = camera.pose(3600.0)
    assert np.isfinite(position).all()
    assert math.dist(position, camera.target) == pytest.approx(math.dist(camera.position, camera.target))


def test_registry_refuses_stage_files_linked_from_outside(assets: Path, tmp_path_factory) -> None:
    elsewhere = tmp_path_factory.mktemp("elsewhere")
    (elsewhere / "stages").mkdir()
    (elsewhere / "stages" / "far.toml").write_text(MINIMAL)
    (assets / "stages" / "far.toml").symlink_to(elsewhere / "stages" / "far.toml")
    (assets / "stages" / "loop.toml").symlink_to(assets / "stages" / "loop.toml")
    write(assets, MINIMAL, "alpha")
    (assets / "stages" / "beta.toml").symlink_to(assets / "stages" / "alpha.toml")  # a link inside: fine
    stages, broken = scan_stages([assets / "stages"])
    assert [s.name for s in stages] == ["alpha", "beta"]  # the name comes from the link's own file name
    reasons = {item.path.name: item.reason for item in broken}
    assert reasons["far.toml"].startswith("stage file is a link out of its folder")
    assert reasons["loop.toml"].startswith("stage file cannot be resolved")


@pytest.mark.parametrize("path, message", [
    ("models/\\u0000box.glb", "contains a NUL character"),
    ("models/" + "a" * 5000 + ".glb", "model file not found"),
    ("models/loop.glb", "cannot be resolved"),
])
def test_paths_that_break_the_file_system_are_refused(assets: Path, path: str, message: str) -> None:
    (assets / "models" / "loop.glb").symlink_to(assets / "models" / "loop.glb")
    with pytest.raises(StageError, match=message):
        load_stage(write(assets, f'[[models]]\npath = "{path}"\n'))


HUGE = "1" * 400


@pytest.mark.parametrize("extra", [
    f"[camera]\nfov = {HUGE}", f"[camera]\nnear = {HUGE}", f"[camera]\nposition = [0, {HUGE}, 1]",
    f"[light]\ninner_deg = -{HUGE}", f"[light]\ncolor = {HUGE}", f"[sky]\nclouds = {{ coverage = {HUGE} }}",
    "[camera]\nfov = 1e309", f"[camera]\norbit_deg_per_s = {HUGE}", "[camera]\nfov = true",
])
def test_huge_numbers_are_one_clear_error(assets: Path, extra: str) -> None:
    head, _, tables = extra.partition("[")
    path = write(assets, f"{head}\n{MINIMAL}" + (f"[{tables}\n" if tables else ""))
    with pytest.raises(StageError) as caught:
        load_stage(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: ") and len(message) < len(str(path)) + 200, message
