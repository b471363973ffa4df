"""Fuzz model files: damaged .obj text and .glb bytes load as finite meshes or raise ModelError naming the file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh
from hypothesis import HealthCheck, example, given, settings
from PIL import Image

from game.scenes.model import ModelData, ModelError, load_model
from tests.fuzz.mutations import damaged

CASES = 1500  # per binary format (.obj, .glb); .gltf gets GLTF_CASES
GLTF_CASES = 1000
OBJ = b"""mtllib box.mtl
o box
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
usemtl skin
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/3/1
f -1/-1/-1 -2/-2/-1 -3/-3/-1
"""
MTL = "newmtl skin\nKd 0.8 0.2 0.1\nmap_Kd skin.png\n"


def _check(path: Path, data: bytes) -> None:
    path.write_bytes(data)
    try:
        model = load_model(path)
    except ModelError as exc:
        assert str(exc).startswith(f"{path}: "), exc
        return
    assert isinstance(model, ModelData) and model.meshes
    for mesh in model.meshes:
        assert np.isfinite(mesh.positions).all() and np.isfinite(mesh.normals).all()
        assert mesh.indices.size and int(mesh.indices.max()) < mesh.vertex_count
        assert np.isfinite(mesh.transform).all()


def test_damaged_obj_files(tmp_path: Path) -> None:
    (tmp_path / "box.mtl").write_text(MTL)
    Image.new("RGBA", (4, 4), (200, 40, 20, 255)).save(tmp_path / "skin.png")
    path = tmp_path / "box.obj"
    path.write_bytes(OBJ)
    assert load_model(path).meshes[0].texture is not None  # the base case is valid and textured

    @settings(max_examples=CASES, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(data=damaged(OBJ))
    def check(data: bytes) -> None:
        _check(path, data)

    check()


def test_damaged_glb_files(tmp_path: Path) -> None:
    box = trimesh.creation.box()
    box.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(1).random((len(box.vertices), 2)),
                                               image=Image.new("RGB", (4, 4), (10, 200, 30)))
    scene = trimesh.Scene()
    scene.add_geometry(box, node_name="a", transform=trimesh.transformations.translation_matrix([1, 0, 0]))
    scene.add_geometry(trimesh.creation.icosphere(1), node_name="b")
    base = scene.export(file_type="glb")
    path = tmp_path / "scene.glb"
    path.write_bytes(base)
    assert len(load_model(path).meshes) == 2  # the base case is valid

    @settings(max_examples=CASES, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(data=damaged(base, max_edits=3))
    def check(data: bytes) -> None:
        _check(path, data)

    check()


def test_damaged_gltf_files(tmp_path: Path) -> None:
    """A .gltf (JSON) with its buffer in a separate file: the JSON is what gets damaged."""
    files = trimesh.Scene(trimesh.creation.box()).export(file_type="gltf")
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    path = tmp_path / "model.gltf"
    assert len(load_model(path).meshes) == 1  # the base case is valid

    @settings(max_examples=GLTF_CASES, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(data=damaged(files["model.gltf"], max_edits=4))
    @example(data=b"[" * 100000)  # found by the fuzzer: RecursionError escaped json.loads
    def check(data: bytes) -> None:
        _check(path, data)

    check()
