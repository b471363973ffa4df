"""The procedural builders (GL-free): monument layout facts, shapes, determinism, compact loadable .glb files."""

from __future__ import annotations

import argparse
import io
import json
import math
import struct
from pathlib import Path

import numpy as np
import pytest
import trimesh

from game.commands.build_assets import ProgressBar, add_build_assets_parser, cmd_build_assets, differing
from game.stages.builders import campus, showcase, stonehenge, stonehenge_plan, teapot_data, textures
from game.stages.builders.glb import GlbWriter, Material
from game.stages.builders.rock import RockStyle, make_rock
from game.stages.builders.teapot import teapot, torus_knot
from game.stages.model import load_model

ASSETS = Path(__file__).resolve().parents[2] / "assets"


def _gltf(path: Path) -> dict:
    data = path.read_bytes()
    length = struct.unpack_from("<I", data, 12)[0]
    return json.loads(data[20:20 + length])


@pytest.fixture(scope="module")
def stonehenge_glb(tmp_path_factory) -> Path:
    return stonehenge.write_stonehenge(tmp_path_factory.mktemp("models") / "stonehenge.glb")


def _radius_phi(stone: stonehenge_plan.Stone) -> tuple[float, float]:
    d = stonehenge_plan.axis_direction()
    along, across = stone.x * d[0] + stone.z * d[1], -stone.x * d[1] + stone.z * d[0]
    return math.hypot(stone.x, stone.z), math.degrees(math.atan2(across, along))


def test_sarsen_circle_has_30_uprights_on_its_radius_and_a_gap_on_the_axis():
    stones = stonehenge_plan.monument(stonehenge.SEED)
    uprights = [s for s in stones if s.group == "sarsen_uprights"]
    lintels = [s for s in stones if s.group == "sarsen_lintels"]
    assert len(uprights) == 30 and len(lintels) == 30
    radii, phis = zip(*map(_radius_phi, uprights), strict=True)
    np.testing.assert_allclose(radii, stonehenge_plan.SARSEN_RADIUS, atol=1e-9)
    outer_diameter = 2 * max(r + s.size[2] / 2 for r, s in zip(radii, uprights, strict=True))
    assert 32.0 < outer_diameter < 34.0  # published: about 33 m
    assert min(abs(p) for p in phis) == pytest.approx(6.0)  # the entrance: no upright on the axis
    assert all(s.base_y + s.size[1] == pytest.approx(stonehenge_plan.UPRIGHT_HEIGHT) for s in uprights)
    assert all(s.base_y == pytest.approx(stonehenge_plan.UPRIGHT_HEIGHT - 0.02) for s in lintels)


def test_trilithon_horseshoe_opens_north_east_and_rises_to_the_great_trilithon():
    stones = [s for s in stonehenge_plan.monument(stonehenge.SEED) if s.group == "trilithons"]
    assert len(stones) == 15  # five pairs and five lintels
    lintels = [s for s in stones if s.name.endswith("lintel")]
    phis = [abs(_radius_phi(s)[1]) for s in lintels]
    assert all(p > 80.0 for p in phis)  # all on the south-west side of a line across the axis
    heights = [s.base_y for s in lintels]
    assert heights[0] == max(heights) and abs(_radius_phi(lintels[0])[1]) == pytest.approx(180.0)


def test_heel_stone_stands_on_the_axis_and_bluestones_are_counted():
    stones = {s.name: s for s in stonehenge_plan.monument(stonehenge.SEED)}
    radius, phi = _radius_phi(stones["heel_stone"])
    assert radius == pytest.approx(stonehenge_plan.HEEL_DISTANCE) and phi == pytest.approx(0.0, abs=1e-9)
    assert stones["heel_stone"].x > 0 and stones["heel_stone"].z < 0  # north-east: +x east, -z north
    blue = [s for s in stones.values() if s.group == "bluestones"]
    assert len(blue) == 79
    for name in ("altar_stone", "slaughter_stone", "station_91", "station_94"):
        assert name in stones


def test_ground_has_bank_and_ditch_and_an_entrance_on_the_axis():
    d = stonehenge_plan.axis_direction()
    side = np.array([-d[1], d[0]])  # across the axis

    def height(direction: np.ndarray, radius: float) -> float:
        return float(stonehenge.ground_height(direction[:1] * radius, direction[1:] * radius)[0])

    assert height(side, stonehenge.DITCH_RADIUS) < -0.6 and height(side, stonehenge.BANK_RADIUS) > 0.4
    assert abs(height(d, stonehenge.DITCH_RADIUS)) < 0.5 and abs(height(d, stonehenge.BANK_RADIUS)) < 0.5


def test_rocks_are_closed_outward_and_differ_per_seed():
    style = RockStyle(taper=0.1, lean_deg=2.0)
    a = make_rock(np.random.default_rng(1), (2.0, 4.0, 1.0), style)
    b = make_rock(np.random.default_rng(1), (2.0, 4.0, 1.0), style)
    c = make_rock(np.random.default_rng(2), (2.0, 4.0, 1.0), style)
    mesh = trimesh.Trimesh(a.positions, a.faces, process=False)
    assert mesh.is_watertight and mesh.volume > 0
    np.testing.assert_array_equal(a.positions, b.positions)
    assert np.abs(a.positions - c.positions).max() > 0.01


def test_lintel_is_bent_round_the_circle():
    rock = make_rock(np.random.default_rng(3), (3.2, 0.8, 1.0), RockStyle(roughness=0.0, bulge=0.0,
                                                                          bend_radius=15.6))
    ends = rock.positions[np.abs(rock.positions[:, 0]) > 1.5]
    middle = rock.positions[np.abs(rock.positions[:, 0]) < 0.2]
    assert ends[:, 2].max() < middle[:, 2].max() - 0.05  # the ends curve back towards the centre


def test_stonehenge_glb_is_big_enough_compact_and_loads(stonehenge_glb):
    assert stonehenge_glb.stat().st_size <= 2.5 * 1024 * 1024
    assert load_model(stonehenge_glb).vertex_count >= 60_000
    scene = trimesh.load(str(stonehenge_glb), force="scene")
    assert {"ground", "sarsen_uprights", "trilithons", "bluestones"} <= set(scene.geometry)
    accessors = _gltf(stonehenge_glb)["accessors"]
    assert {a["componentType"] for a in accessors if a["type"] == "SCALAR"} == {5123}  # uint16 indices


def test_builds_are_deterministic_and_match_the_committed_files(tmp_path, stonehenge_glb):
    assert stonehenge_glb.read_bytes() == stonehenge.build_stonehenge()
    assert stonehenge_glb.read_bytes() == (ASSETS / "models" / "stonehenge.glb").read_bytes()
    written = campus.write_campus(tmp_path) + [showcase.write_showcase(tmp_path / "showcase.glb")]
    assert differing(written, tmp_path, ASSETS / "models") == []
    assert textures.stone_png() == (ASSETS / "textures" / "stone.png").read_bytes()


def test_campus_and_showcase_models_load_with_their_counts():
    campus_model = load_model(ASSETS / "models" / "campus.glb")
    assert campus_model.vertex_count >= 8_000
    names = {m.name for m in campus_model.meshes}
    assert {"library_walls", "theatre_walls", "office_walls", "rotunda_walls"} <= names
    textured = [m for m in campus_model.meshes if m.texture is not None]
    assert len(textured) == 4 and all(m.uvs is not None for m in textured)
    scene = trimesh.load(str(ASSETS / "models" / "showcase.glb"), force="scene")
    assert {"teapot", "trefoil_knot", "plinths"} <= set(scene.geometry)


def test_teapot_from_the_published_patches():
    assert len(teapot_data.PATCHES) == 32 and len(teapot_data.POINTS) == 306
    assert all(len(p) == 16 and min(p) >= 1 and max(p) <= 306 for p in teapot_data.PATCHES)
    pot = teapot(8)
    lo, hi = pot.positions.min(axis=0), pot.positions.max(axis=0)
    np.testing.assert_allclose([lo[1], hi[1]], [0.0, 3.15], atol=1e-9)  # bottom to knob, y up
    np.testing.assert_allclose([lo[0], hi[0]], [-3.0, 3.434], atol=0.01)  # handle to spout tip
    assert len(np.unique(np.round(pot.positions, 6), axis=0)) == len(pot.positions)  # welded
    assert trimesh.Trimesh(pot.positions, pot.faces, process=False).volume > 0  # faces point outward


def test_torus_knot_is_a_closed_tube():
    surface = torus_knot(segments=120, sides=12)
    knot = trimesh.Trimesh(surface.positions, surface.faces, process=False)
    assert knot.is_watertight and knot.volume > 0


def test_glb_writer_picks_index_width_and_checks_indices(tmp_path):
    writer = GlbWriter()
    triangle = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    writer.add_node("t", writer.add_mesh("t", triangle, [[0, 1, 2]], Material("m")))
    big = np.zeros((70_000, 3), np.float32)
    big[:3] = triangle
    writer.add_node("big", writer.add_mesh("big", big, [[0, 1, 2]], Material("m")))
    (tmp_path / "w.glb").write_bytes(writer.to_bytes())
    document = _gltf(tmp_path / "w.glb")
    kinds = [a["componentType"] for a in document["accessors"] if a["type"] == "SCALAR"]
    assert kinds == [5123, 5125] and len(document["materials"]) == 1
    with pytest.raises(ValueError, match="out of range"):
        writer.add_mesh("bad", triangle, [[0, 1, 3]], Material("m"))


def test_progress_bar_and_check_command(capsys):
    stream = io.StringIO()
    bar = ProgressBar(2, stream, width=4)
    bar.step("a")
    bar.step("b")
    assert stream.getvalue() == "\r[##--] 1/2 a               \r[####] 2/2 b               \n"
    parser = argparse.ArgumentParser()
    add_build_assets_parser(parser.add_subparsers(dest="command"))
    assert cmd_build_assets(parser.parse_args(["build-assets", "--check"])) == 0
    assert "18 of 18 files match" in capsys.readouterr().out
