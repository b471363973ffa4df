"""StageRenderer: passes reported, sky first, clean release, culling, textures the right way up, commands."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

from game.render.context import RenderContext
from game.render.effects import EffectError, effect_class
from game.render.effects.base import DrawItem, Material
from game.render.math3d import translate
from game.render.sky import sky_inverse_view_projection
from game.render.stage_renderer import StageRenderer, boxes_outside, frustum_planes
from game.stages import find_stage, load_stage
from tests.gl.golden import assert_matches_golden

SIZE = (256, 192)
REPO = Path(__file__).resolve().parents[2]


def draw(ctx: RenderContext, renderer: StageRenderer, t: float = 0.0, extra=(), size: tuple[int, int] = SIZE,
         players: int = 1) -> np.ndarray:
    """One frame into an 8-bit offscreen target, RGB top row first."""
    color = ctx.texture2d(size, 4, label="test:stage:color")
    depth = ctx.renderbuffer(size, "depth24")
    target = ctx.framebuffer([color], depth)
    try:
        target.use()
        renderer.render(t, size, extra, players=players)
        return target.read(3)
    finally:
        for obj in (target, depth, color):
            obj.release()


def write_stage(root: Path, name: str, body: str) -> Path:
    (root / "stages").mkdir(parents=True, exist_ok=True)
    path = root / "stages" / f"{name}.toml"
    path.write_text(body)
    return path


@pytest.fixture(scope="module")
def assets(tmp_path_factory) -> Path:
    """An asset root with a unit box, a far-away box and a two-tone textured quad (top red, bottom blue)."""
    root = tmp_path_factory.mktemp("assets")
    (root / "models").mkdir()
    trimesh.creation.box((1, 1, 1)).export(str(root / "models" / "box.glb"))
    pixels = np.zeros((8, 4, 4), np.uint8)
    pixels[:4] = (255, 0, 0, 255)
    pixels[4:] = (0, 0, 255, 255)
    vertices = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float64)
    quad = trimesh.Trimesh(vertices, [[0, 1, 2], [0, 2, 3]], process=False)
    quad.visual = trimesh.visual.TextureVisuals(uv=(vertices[:, :2] + 1) / 2, material=(
        trimesh.visual.material.PBRMaterial(baseColorTexture=Image.fromarray(pixels, "RGBA"))))
    trimesh.Scene(quad).export(str(root / "models" / "quad.glb"))
    return root


CAMERA = '[camera]\nposition = [0, 0, 4]\ntarget = [0, 0, 0]\nfov = 60\n'
BRIGHT = '[light]\nposition = [0, 0, 5]\ntarget = [0, 0, 0]\nouter_deg = 60\ninner_deg = 50\nambient = 1.0\n'


def test_pass_list_and_sky_first(ctx: RenderContext) -> None:
    renderer = StageRenderer(ctx, find_stage("simple"))
    try:
        frame = draw(ctx, renderer)
        assert renderer.last_passes == ["sky", "lit"]
        assert renderer.render(0.0, SIZE) == ["sky", "lit"]  # also returned
        assert frame[0].mean() > 20  # the sky, not the black clear colour, fills the top row
    finally:
        renderer.release()


@pytest.mark.parametrize(("effect", "first", "second", "depth_maps"), [
    ("toon", ["sky", "toon", "outline"], ["sky", "toon", "outline"], 0),
    ("shadow", ["sky", "shadow_map", "lit"], ["sky", "lit"], 1),
])
def test_pass_lists_per_effect(ctx: RenderContext, effect: str, first: list, second: list, depth_maps: int) -> None:
    """Toon: no shadow pass and no shadow map at all; shadow: no outline, and the static map made once."""
    own = RenderContext(screen_size=ctx.screen.size)
    renderer = StageRenderer(own, find_stage("simple"), effect)
    try:
        draw(own, renderer, 0.0)
        assert renderer.last_passes == first
        draw(own, renderer, 0.5)  # the camera moved, the light and the static casters did not
        assert renderer.last_passes == second
        depth = [obj for obj in own.live_objects() if obj.kind == "texture" and obj.depth]
        assert len(depth) == depth_maps
    finally:
        renderer.release()


@pytest.mark.parametrize("resolution, tolerance", [(1.0, 2.5), (0.5, 3.0)])
def test_sky_matches_its_gradient(ctx: RenderContext, assets: Path, resolution: float, tolerance: float) -> None:
    """Full resolution within 8-bit rounding; half resolution, scaled up, within half a step more (smooth rows)."""
    stage = load_stage(write_stage(assets, "sky", '[[models]]\npath = "models/box.glb"\ntranslate = [0, 0, -50]\n'
                                   '[camera]\nposition = [0, 1, 0]\ntarget = [0, 1.2, -1]\nfov = 70\n'
                                   '[sky]\ntop = [0.1, 0.2, 0.9]\nhorizon = [0.9, 0.8, 0.7]\n'
                                   f'bottom = [0.2, 0.1, 0.0]\nresolution = {resolution}\n'))
    renderer = StageRenderer(ctx, stage)
    try:
        frame = draw(ctx, renderer).astype(float) / 255.0
        view = renderer.scene_view(0.0, SIZE)
    finally:
        renderer.release()
    inverse = sky_inverse_view_projection(view.view, view.proj)
    for row in (0, SIZE[1] // 3, SIZE[1] - 1):
        col = 10
        ndc = np.array([(col + 0.5) / SIZE[0] * 2 - 1, 1 - (row + 0.5) / SIZE[1] * 2, 0.0, 1.0])
        h = inverse @ ndc
        d = h[:3] / h[3]
        e = d[1] / np.linalg.norm(d)
        sky = stage.sky
        expected = (np.add(sky.horizon, (np.subtract(sky.top, sky.horizon)) * e**0.5) if e >= 0 else
                    np.add(sky.horizon, np.subtract(sky.bottom, sky.horizon) * (-e) ** 0.35))
        np.testing.assert_allclose(frame[row, col], expected, atol=tolerance / 255)


def test_no_sky_means_no_sky_pass(ctx: RenderContext, assets: Path) -> None:
    stage = load_stage(write_stage(assets, "nosky", f'[[models]]\npath = "models/box.glb"\n{CAMERA}'
                                   '[sky]\nkind = "none"\n'))
    renderer = StageRenderer(ctx, stage)
    try:
        frame = draw(ctx, renderer)
        assert renderer.last_passes == ["lit"]
        assert frame[0, 0].tolist() == [0, 0, 0] and frame[SIZE[1] // 2, SIZE[0] // 2].max() > 0
    finally:
        renderer.release()


EFFECT_RUNS = {  # effect override, its params, the passes of the second frame (a moving caster present)
    "phong": ({}, ["sky", "lit"]),
    "toon": ({"edges": True}, ["sky", "toon", "outline", "edges"]),
    "shadow": ({"map_size": 512, "filter": "pcss"}, ["sky", "shadow_dynamic", "lit"]),
}


@pytest.mark.parametrize("effect", sorted(EFFECT_RUNS))
def test_load_and_release_twenty_times_leaks_nothing(ctx: RenderContext, effect: str) -> None:
    """Twenty loads of the simple stage, each drawing two frames with a moving caster: nothing stays alive."""
    params, second_passes = EFFECT_RUNS[effect]
    own = RenderContext(screen_size=ctx.screen.size)  # its own counts, on the shared GL context
    ball = trimesh.creation.icosphere(2, radius=0.4)
    stage = find_stage("simple")
    for _ in range(20):
        renderer = StageRenderer(own, stage, effect, params)
        mesh = own.mesh({"in_position": ball.vertices, "in_normal": ball.vertex_normals}, ball.faces)
        dancer = DrawItem(mesh=mesh, model=translate(0.0, 1.0, 0.0), material=Material(), static=False,
                          name="dancer")
        draw(own, renderer, 0.0, [dancer])
        dancer.model = translate(0.3, 1.0, 0.0)
        draw(own, renderer, 0.1, [dancer])
        assert renderer.last_passes == second_passes
        renderer.release()
        renderer.release()  # idempotent
        mesh.release()
    stats = own.stats()
    for kind, counts in stats.items():
        assert counts["created"] == counts["released"], f"{kind}: {counts}"
    made = {kind for kind, counts in stats.items() if counts["created"]}
    expected = {"buffer", "vertex_array", "program", "texture"}
    expected |= {"framebuffer", "renderbuffer"}  # the test's own targets
    expected |= {"sampler"} if effect == "shadow" else set()
    assert made == expected, made
    assert not own.live_objects()


def test_a_failed_load_releases_what_it_made(ctx: RenderContext, monkeypatch) -> None:
    import game.render.effects as effects

    monkeypatch.setattr(effects, "effect_table", lambda: {"phong": "game.render.effects.not_written_yet:Gone"})
    live = len(ctx.live_objects())
    with pytest.raises(EffectError, match="effect 'phong': its module game.render.effects.not_written_yet"):
        StageRenderer(ctx, find_stage("simple"))
    assert len(ctx.live_objects()) == live


def test_registry_names_unknown_effects() -> None:
    with pytest.raises(EffectError, match="unknown effect 'sketch'; registered effects: phong, toon, shadow"):
        effect_class("sketch")


def test_culling_drops_items_outside_the_frustum(ctx: RenderContext, assets: Path) -> None:
    stage = load_stage(write_stage(assets, "cull", '[[models]]\npath = "models/box.glb"\n'
                                   '[[models]]\npath = "models/box.glb"\ntranslate = [0, 0, 40]\n' + CAMERA))
    renderer = StageRenderer(ctx, stage)
    try:
        front, behind = renderer.items
        outside_left = DrawItem(mesh=front.mesh, model=front.model, material=Material(), name="dancer",
                                bounds=np.array([[-60.0, -1, -1], [-58, 1, 1]]), static=False)
        unbounded = DrawItem(mesh=front.mesh, model=front.model, material=Material(), name="unbounded")
        view = renderer.scene_view(0.0, SIZE)
        kept = renderer.visible_items([*renderer.items, outside_left, unbounded], view)
        assert kept == [front, unbounded]
        assert renderer.last_culled == [behind.name, "dancer"]
        draw(ctx, renderer)
        assert renderer.last_culled == [behind.name]
    finally:
        renderer.release()


def test_frustum_box_test() -> None:
    from game.render.math3d import look_at, perspective

    planes = frustum_planes(perspective(60, 1.0, 0.1, 10.0) @ look_at((0, 0, 0), (0, 0, -1)))
    boxes = np.array([
        [[-0.5, -0.5, -3], [0.5, 0.5, -2]],  # in front
        [[-0.5, -0.5, 1], [0.5, 0.5, 2]],  # behind
        [[-0.5, -0.5, -12], [0.5, 0.5, -11]],  # beyond far
        [[5, -0.5, -3], [6, 0.5, -2]],  # off to the right
        [[-100, -100, -5], [100, 100, -4]],  # larger than the view: kept
        [[1.5, -0.5, -3.01], [2.5, 0.5, -3]],  # straddles the right plane (x = 1.73 at z = -3): kept
    ])
    assert boxes_outside(planes, boxes).tolist() == [False, True, True, True, False, False]


def test_texture_is_drawn_the_right_way_up(ctx: RenderContext, assets: Path) -> None:
    stage = load_stage(write_stage(assets, "quad", f'[[models]]\npath = "models/quad.glb"\n{CAMERA}{BRIGHT}'
                                   '[sky]\nkind = "none"\n'))
    renderer = StageRenderer(ctx, stage)
    try:
        frame = draw(ctx, renderer)
    finally:
        renderer.release()
    middle = SIZE[0] // 2
    upper, lower = frame[SIZE[1] // 2 - 20, middle], frame[SIZE[1] // 2 + 20, middle]
    assert upper[0] > 200 and upper[0] - upper[2] > 150, upper  # the image's top (red) on top (+ highlight)
    assert lower[2] > 200 and lower[2] - lower[0] > 150, lower


def test_frames_are_deterministic_and_the_camera_orbits(ctx: RenderContext) -> None:
    renderer = StageRenderer(ctx, find_stage("simple"))
    try:
        first, again, later = draw(ctx, renderer, 1.5), draw(ctx, renderer, 1.5), draw(ctx, renderer, 9.0)
    finally:
        renderer.release()
    np.testing.assert_array_equal(first, again)
    assert np.abs(first.astype(int) - later).mean() > 5


def test_two_players_shift_the_picture_sideways(ctx: RenderContext) -> None:
    """camera.screen_x: the one player's picture (target at 0.64 of the width) is the two players' (centred)
    moved right by 0.14 of the width, sky, floor and all (a lens shift: no other change on a 16:9 frame)."""
    size = (256, 144)
    renderer = StageRenderer(ctx, find_stage("simple"))
    try:
        one, two = (draw(ctx, renderer, 0.0, size=size, players=p).astype(int) for p in (1, 2))
    finally:
        renderer.release()
    screen_x = renderer.descriptor.camera.screen_x
    shift = round((screen_x[0] - screen_x[1]) * size[0])
    assert shift == 36
    moved = np.abs(one[:, shift:] - two[:, :-shift]).mean()
    assert moved < 3.0 < np.abs(one - two).mean(), moved


@pytest.mark.parametrize("effect", ["phong", "toon", "shadow"])
def test_simple_stage_golden(ctx: RenderContext, effect: str) -> None:
    """The bundled stage in each effect (shadow: its default gauss3 filter and 2048 map)."""
    renderer = StageRenderer(ctx, find_stage("simple"), effect)
    try:
        frame = draw(ctx, renderer, 0.0)
    finally:
        renderer.release()
    assert_matches_golden(frame, f"{effect}_simple_stage", tol=8, max_fail=0.01)


def _run(code: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, SDL_VIDEODRIVER="offscreen", PYOPENGL_PLATFORM="egl", SDL_AUDIODRIVER="dummy")
    return subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True,
                          timeout=120)


def test_render_command_writes_a_png(tmp_path: Path) -> None:
    """The command makes its own offscreen context, so it runs in a child process."""
    out = tmp_path / "frames" / "simple.png"
    args = (f"stage='simple', effect=None, shadow_size=None, filter=None, size=(160, 90), time=2.0, "
            f"out={str(out)!r}, stages_dir=[]")
    result = _run(f"import argparse, sys\nfrom game.commands.stages import cmd_render\n"
                  f"sys.exit(cmd_render(argparse.Namespace({args})))")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "passes sky, lit" in result.stdout
    with Image.open(out) as image:
        assert image.size == (160, 90) and image.mode == "RGB"
        assert np.asarray(image).std() > 10  # a real picture, not a flat fill
    bad = _run("import argparse, sys\nfrom game.commands.stages import cmd_render\n"
               "sys.exit(cmd_render(argparse.Namespace(stage='nope', effect=None, shadow_size=None, filter=None,"
               f" size=None, time=0.0, out={str(out)!r}, stages_dir=[])))")
    assert bad.returncode == 2 and "no stage named 'nope'" in bad.stderr  # command errors go to stderr


def test_stages_command_lists_counts(capsys) -> None:
    import argparse

    from game.commands.stages import cmd_stages

    assert cmd_stages(argparse.Namespace(stages_dir=[])) == 0
    out = capsys.readouterr().out
    assert 'simple: "Simple Floor", effect phong, 1 model, ' in out and " triangles" in out
