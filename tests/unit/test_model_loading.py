"""Model import from real .glb/.gltf and .obj+.mtl files written by trimesh: scene graphs and broken input."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

from game.stages.model import ModelError, load_model

RED, GREEN, BLUE = (255, 0, 0, 255), (0, 255, 0, 255), (0, 0, 255, 255)


def two_tone(width: int = 4, height: int = 8) -> Image.Image:
    """Top half red, bottom half blue: shows whether rows and v stay the right way up."""
    pixels = np.zeros((height, width, 4), np.uint8)
    pixels[: height // 2] = RED
    pixels[height // 2:] = BLUE
    return Image.fromarray(pixels, "RGBA")


def pbr(mesh: trimesh.Trimesh, color, image=None, uv=None) -> trimesh.Trimesh:
    material = trimesh.visual.material.PBRMaterial(baseColorFactor=color, baseColorTexture=image)
    mesh.visual = trimesh.visual.TextureVisuals(uv=uv, material=material)
    return mesh


def textured_quad() -> trimesh.Trimesh:
    vertices = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float64)
    quad = trimesh.Trimesh(vertices, [[0, 1, 2], [0, 2, 3]], process=False)
    return pbr(quad, (255, 255, 255, 255), two_tone(), uv=vertices[:, :2].copy())  # v = 0 at the bottom


def graph_scene() -> trimesh.Scene:
    """A box placed by two nodes (one nested under a parent), a green sphere and a textured quad."""
    move = trimesh.transformations.translation_matrix
    scene = trimesh.Scene()
    box = pbr(trimesh.creation.box((1, 1, 1)), RED)
    scene.add_geometry(box, geom_name="box", node_name="box_a", transform=move((2, 0, 0)))
    scene.graph.update(frame_from=scene.graph.base_frame, frame_to="parent", matrix=move((0, 3, 0)))
    turn = trimesh.transformations.rotation_matrix(np.pi / 2, (0, 1, 0))
    scene.graph.update(frame_from="parent", frame_to="box_b", matrix=turn @ move((1, 0, 0)), geometry="box")
    scene.add_geometry(pbr(trimesh.creation.icosphere(1), GREEN), geom_name="ball", node_name="ball")
    scene.add_geometry(textured_quad(), geom_name="quad", node_name="quad", transform=move((0, 0, -2)))
    return scene


def parts_by_name(model) -> dict:
    return {part.name: part for part in model.meshes}


@pytest.mark.parametrize("suffix", ["glb", "gltf"])
def test_gltf_scene_graph_meshes_transforms_colours_and_texture(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"scene.{suffix}"
    graph_scene().export(str(path))
    model = load_model(path)
    parts = parts_by_name(model)
    assert set(parts) == {"box_a", "box_b", "ball", "quad"}
    np.testing.assert_allclose(parts["box_a"].transform[:3, 3], [2, 0, 0], atol=1e-6)
    # nested node: parent (0, 3, 0) then rotate 90 degrees about y after moving 1 along x -> (0, 3, -1)
    np.testing.assert_allclose(parts["box_b"].transform[:3, 3], [0, 3, -1], atol=1e-6)
    np.testing.assert_allclose(parts["box_b"].bounds()[:, 1], [2.5, 3.5], atol=1e-6)
    assert parts["box_a"].positions is parts["box_b"].positions  # one geometry, shared by two nodes
    np.testing.assert_allclose(parts["box_a"].base_color, [1, 0, 0, 1])
    np.testing.assert_allclose(parts["ball"].base_color, [0, 1, 0, 1])
    quad = parts["quad"]
    assert quad.texture is not None and quad.texture.shape == (8, 4, 4) and quad.texture.dtype == np.uint8
    assert tuple(quad.texture[0, 0]) == RED and tuple(quad.texture[-1, 0]) == BLUE  # image order: top first
    # OpenGL uv convention survives the file's flipped v: the quad's top corners have v = 1
    top = quad.positions[:, 1] > 0.5
    np.testing.assert_allclose(quad.uvs[top, 1], 1.0) and np.testing.assert_allclose(quad.uvs[~top, 1], 0.0)
    for part in model.meshes:
        assert part.positions.dtype == np.float32 and part.normals.dtype == np.float32
        assert part.indices.dtype == np.uint32 and part.indices.shape[1] == 3
        assert part.uvs is None or part.uvs.dtype == np.float32
        np.testing.assert_allclose(np.linalg.norm(part.normals, axis=1), 1.0, atol=1e-5)
        assert part.transform.dtype == np.float64 and part.transform.shape == (4, 4)
    assert model.vertex_count == sum(p.vertex_count for p in model.meshes)
    assert model.triangle_count == 12 + 12 + 80 + 2


def test_obj_mtl_colours_and_texture(tmp_path: Path) -> None:
    scene = trimesh.Scene()
    box = trimesh.creation.box((1, 1, 1))
    # uvs on every mesh: trimesh's OBJ writer numbers "vt" as if each mesh had them
    box.visual = trimesh.visual.TextureVisuals(uv=np.zeros((8, 2)),
                                               material=trimesh.visual.material.SimpleMaterial(diffuse=RED))
    scene.add_geometry(box, geom_name="box")
    scene.add_geometry(textured_quad(), geom_name="quad")
    path = tmp_path / "thing.obj"
    scene.export(str(path))
    assert any(p.suffix == ".mtl" for p in tmp_path.iterdir()) and any(p.suffix == ".png" for p in tmp_path.iterdir())
    model = load_model(path)
    colours = sorted(tuple(np.round(p.base_color, 3)) for p in model.meshes)
    assert (1.0, 0.0, 0.0, 1.0) in colours
    textured = [p for p in model.meshes if p.texture is not None]
    assert len(textured) == 1 and tuple(textured[0].texture[0, 0]) == RED
    quad = textured[0]
    top = quad.positions[:, 1] > 0.5
    np.testing.assert_allclose(quad.uvs[top, 1], 1.0)


def test_missing_normals_are_computed(tmp_path: Path) -> None:
    box = trimesh.creation.box((2, 2, 2))
    box.unmerge_vertices()  # flat faces: each vertex's normal is its face's
    path = tmp_path / "bare.obj"
    path.write_text(trimesh.exchange.obj.export_obj(box, include_normals=False, include_texture=False))
    assert "vn " not in path.read_text()
    (part,) = load_model(path).meshes
    np.testing.assert_allclose(np.linalg.norm(part.normals, axis=1), 1.0, atol=1e-6)
    corners = part.positions[part.indices]  # (M, 3, 3)
    face_normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    face_normals /= np.linalg.norm(face_normals, axis=1, keepdims=True)
    for i in range(3):  # outward and equal to the face normal at every corner
        np.testing.assert_allclose(part.normals[part.indices[:, i]], face_normals, atol=1e-6)


def test_broken_normals_in_the_file_are_recomputed(tmp_path: Path) -> None:
    path = tmp_path / "zero_normals.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n")
    (part,) = load_model(path).meshes
    np.testing.assert_allclose(part.normals, np.tile([0, 0, 1], (3, 1)), atol=1e-6)


def test_zero_area_triangles_are_dropped(tmp_path: Path) -> None:
    path = tmp_path / "slivers.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 1 1 3\n")
    (part,) = load_model(path).meshes
    assert part.triangle_count == 1
    assert np.isfinite(part.normals).all()
    only_slivers = tmp_path / "slivers_only.obj"
    only_slivers.write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    with pytest.raises(ModelError, match=r"slivers_only\.obj: no triangles with area"):
        load_model(only_slivers)


def test_nan_vertex_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "nan.obj"
    trimesh.creation.box().export(str(path))
    lines = path.read_text().splitlines()
    first_vertex = next(i for i, line in enumerate(lines) if line.startswith("v "))
    lines[first_vertex] = "v nan 0.5 0.5"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ModelError, match=r"nan\.obj: .*NaN or infinite coordinates in 1 of"):
        load_model(path)


def test_infinite_vertex_in_glb(tmp_path: Path) -> None:
    path = tmp_path / "inf.glb"
    mesh = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    trimesh.Scene(mesh).export(str(path))
    _patch_glb_accessor(path, "POSITION", 4, struct.pack("<f", float("inf")))
    with pytest.raises(ModelError, match=r"inf\.glb: .*NaN or infinite"):
        load_model(path)


def test_out_of_range_indices(tmp_path: Path) -> None:
    glb = tmp_path / "oob.glb"
    trimesh.Scene(trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)).export(str(glb))
    _patch_glb_accessor(glb, "indices", 8, struct.pack("<I", 77))  # the third index
    with pytest.raises(ModelError, match=r"oob\.glb: .*triangle index 77 out of range for 3 vertices"):
        load_model(glb)
    obj = tmp_path / "oob.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(ModelError, match=r"oob\.obj: line 4: face refers to vertex 9 but only 3"):
        load_model(obj)


def test_missing_texture_names_the_file(tmp_path: Path) -> None:
    obj = tmp_path / "quad.obj"
    textured_quad().export(str(obj))
    (png,) = tmp_path.glob("*.png")
    png.unlink()
    with pytest.raises(ModelError, match=rf"quad\.obj: texture \(in .*\.mtl\) '{png.name}' not found"):
        load_model(obj)
    gltf_dir = tmp_path / "gltf"
    gltf_dir.mkdir()
    gltf = gltf_dir / "quad.gltf"
    trimesh.Scene(textured_quad()).export(str(gltf))
    document = json.loads(gltf.read_text())
    document["images"] = [{"uri": "textures/quad.png"}]  # an external image that was never copied
    gltf.write_text(json.dumps(document))
    with pytest.raises(ModelError, match=r"quad\.gltf: texture 'textures/quad\.png' not found"):
        load_model(gltf)


def test_a_damaged_embedded_texture_names_the_file(tmp_path: Path) -> None:
    """PIL decodes lazily: a GLB whose PNG has a valid header but broken data fails at conversion (the fuzzer
    found this one escaping as OSError)."""
    path = tmp_path / "quad.glb"
    trimesh.Scene(textured_quad()).export(str(path))
    data = bytearray(path.read_bytes())
    start = data.index(b"IDAT") + 4  # the image's compressed pixels, inside the binary chunk
    data[start:start + 12] = b"\xff" * 12
    path.write_bytes(bytes(data))
    with pytest.raises(ModelError, match=r"quad\.glb: mesh .* has a texture that cannot be decoded"):
        load_model(path)


def test_references_outside_the_model_folder_are_refused(tmp_path: Path) -> None:
    folder = tmp_path / "model"
    folder.mkdir()
    two_tone().save(tmp_path / "outside.png")
    gltf = folder / "quad.gltf"
    trimesh.Scene(textured_quad()).export(str(gltf))
    document = json.loads(gltf.read_text())
    document["images"] = [{"uri": "../outside.png"}]
    gltf.write_text(json.dumps(document))
    with pytest.raises(ModelError, match="outside the model's folder"):
        load_model(gltf)


def test_missing_material_library(tmp_path: Path) -> None:
    path = tmp_path / "lonely.obj"
    path.write_text("mtllib lonely.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(ModelError, match=r"lonely\.obj: material library 'lonely\.mtl' not found"):
        load_model(path)


@pytest.mark.parametrize("name, content, message", [
    ("model.fbx", b"", "unsupported model format '.fbx'"),
    ("junk.glb", b"not a glb at all", "cannot be read as glTF: not a binary glTF file"),
    ("junk.gltf", b"{ broken", "cannot be read as glTF"),
])
def test_unreadable_files(tmp_path: Path, name: str, content: bytes, message: str) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(ModelError, match=message) as info:
        load_model(path)
    assert str(info.value).startswith(str(path))


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match="model file not found"):
        load_model(tmp_path / "nothing.glb")


def _patch_glb_accessor(path: Path, attribute: str, byte_offset: int, value: bytes) -> None:
    """Overwrite bytes of one accessor of the first primitive ("indices" or an attribute) in a .glb."""
    data = bytearray(path.read_bytes())
    (json_length,) = struct.unpack_from("<I", data, 12)
    document = json.loads(data[20:20 + json_length])
    primitive = document["meshes"][0]["primitives"][0]
    accessor = document["accessors"][primitive["indices"] if attribute == "indices" else
                                     primitive["attributes"][attribute]]
    view = document["bufferViews"][accessor["bufferView"]]
    start = 20 + json_length + 8 + view.get("byteOffset", 0) + accessor.get("byteOffset", 0) + byte_offset
    data[start:start + len(value)] = value
    path.write_bytes(bytes(data))


def test_mtl_texture_names_with_spaces_and_options(tmp_path: Path) -> None:
    two_tone().save(tmp_path / "my tex.png")
    (tmp_path / "m.mtl").write_text("newmtl a\nKd 1 1 1\nmap_Kd my tex.png\n")
    obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl a\nf 1/1 2/2 3/3\n"
    (tmp_path / "ok.obj").write_text(obj)
    (part,) = load_model(tmp_path / "ok.obj").meshes
    assert part.texture is not None and part.uvs is not None
    (tmp_path / "m.mtl").write_text("newmtl a\nmap_Kd -s 2 2 1 my tex.png\n")
    with pytest.raises(ModelError, match=r"ok\.obj: texture options are not supported in m\.mtl"):
        load_model(tmp_path / "ok.obj")


def _outside_setup(tmp_path: Path) -> tuple[Path, Path]:
    """A model folder and a texture next to it (outside it), also linked from inside."""
    folder = tmp_path / "model"
    folder.mkdir()
    outside = tmp_path / "secret.png"
    two_tone().save(outside)
    (folder / "linked.png").symlink_to(outside)
    return folder, outside


@pytest.mark.parametrize("uri", ["../secret.png", "ABSOLUTE", "linked.png", "sub/../../secret.png"])
def test_gltf_texture_uris_stay_inside(tmp_path: Path, uri: str) -> None:
    folder, outside = _outside_setup(tmp_path)
    gltf = folder / "quad.gltf"
    trimesh.Scene(textured_quad()).export(str(gltf))
    document = json.loads(gltf.read_text())
    document["images"] = [{"uri": str(outside) if uri == "ABSOLUTE" else uri}]
    gltf.write_text(json.dumps(document))
    with pytest.raises(ModelError, match=r"quad\.gltf: texture .* (outside the model's folder|absolute path)"):
        load_model(gltf)


@pytest.mark.parametrize("mtl_line, obj_head", [
    ("map_Kd ../secret.png", ""),
    ("MAP_KD ../secret.png", ""),  # trimesh reads the key in any case
    ("map_Kd ABSOLUTE", ""),
    ("map_Kd linked.png", ""),
    ("map_Kd skin.png", "# mtllib ../elsewhere.mtl\n"),  # trimesh takes the first "mtllib" even in a comment
])
def test_obj_material_and_texture_paths_stay_inside(tmp_path: Path, mtl_line: str, obj_head: str) -> None:
    folder, outside = _outside_setup(tmp_path)
    two_tone().save(folder / "skin.png")
    (tmp_path / "elsewhere.mtl").write_text("newmtl a\nmap_Kd secret.png\n")
    (folder / "m.mtl").write_text(f"newmtl a\nKd 1 1 1\n{mtl_line.replace('ABSOLUTE', str(outside))}\n")
    obj = folder / "quad.obj"
    obj.write_text(obj_head + "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl a\n"
                   "f 1/1 2/2 3/3\n")
    with pytest.raises(ModelError, match=r"quad\.obj: .* (outside the model's folder|absolute path)"):
        load_model(obj)


def test_obj_references_that_break_the_file_system(tmp_path: Path) -> None:
    """A name too long for the file system, a NUL byte and a symlink loop are refused, not raised as OSError."""
    base = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
    (tmp_path / "loop.mtl").symlink_to(tmp_path / "loop.mtl")
    for library, message in ((f"{'m' * 5000}.mtl", "not found"), ("a\0b.mtl", "NUL"),
                             ("loop.mtl", "cannot be resolved")):
        (tmp_path / "x.obj").write_text(f"mtllib {library}\n{base}")
        with pytest.raises(ModelError, match=rf"x\.obj: material library .*{message}"):
            load_model(tmp_path / "x.obj")


def test_short_vertex_lines_are_refused(tmp_path: Path) -> None:
    (tmp_path / "short.obj").write_text("v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(ModelError, match=r"short\.obj: line 1: a vertex needs x, y and z"):
        load_model(tmp_path / "short.obj")


# -- issue 14: what is uploaded is float32: values finite in float64 but not in float32 are refused ----------

@pytest.mark.parametrize("far", ["1e39", "-3.5e38", "9" * 39, "1" * 309])
def test_a_vertex_beyond_float32_is_refused(tmp_path: Path, far: str) -> None:
    """A big triangle (not degenerate at its own scale) whose corners are finite in float64, not in float32."""
    path = tmp_path / "far.obj"
    path.write_text(f"v 0 0 0\nv {far} 0 0\nv 0 {far} 0\nf 1 2 3\n")
    with pytest.raises(ModelError, match=r"far\.obj: mesh .* (NaN or infinite|beyond the float32 range)"):
        load_model(path)


def test_texture_coordinates_beyond_float32_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "uv.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1e39 0\nvt 0 1\nf 1/1 2/2 3/3\n")
    with pytest.raises(ModelError, match=r"uv\.obj: mesh .* texture coordinates"):
        load_model(path)


def test_a_node_transform_beyond_float32_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "scaled.gltf"
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box(), node_name="box", transform=np.diag([1e39, 1.0, 1.0, 1.0]))
    scene.export(str(path))
    with pytest.raises(ModelError, match=r"scaled\.gltf: node .* transform"):
        load_model(path)


@pytest.mark.parametrize("digits", [400, 5000])  # 5000 digits pass Python's int() limit: "bad face index"
def test_a_huge_face_index_is_cut_in_the_message(tmp_path: Path, digits: int) -> None:
    path = tmp_path / "index.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 " + "9" * digits + "\n")
    with pytest.raises(ModelError, match=r"index\.obj: line 4: (face refers to vertex|bad face index)") as info:
        load_model(path)
    assert len(str(info.value)) < 300
