"""Texture images are checked from their headers before a pixel is decoded: wider than the GL texture limit,
or over the decoded-pixel budget, is one ModelError (RampError for ramps) naming the file, and quick."""

from __future__ import annotations

import base64
import io
import json
import struct
import time
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

from game.image_limits import MAX_PIXELS, MAX_SIDE, header_problem, size_problem
from game.render.ramps import RampError, load_ramp
from game.stages.model import ModelError, load_model

OBJ = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl skin\nf 1/1 2/2 3/3\n"
WIDE = (100000, 1)  # wider than any GL's texture limit, 375 bytes of PNG
HUGE = (12000, 12000)  # 144 million pixels: 576 MB as RGBA, from a 17 kB one-bit PNG


def _png(size: tuple[int, int]) -> bytes:
    buffer = io.BytesIO()
    Image.new("1" if size[0] * size[1] > 10 ** 6 else "RGB", size).save(buffer, format="PNG")
    return buffer.getvalue()


def _obj(folder: Path, size: tuple[int, int]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "skin.png").write_bytes(_png(size))
    (folder / "m.mtl").write_text("newmtl skin\nKd 1 1 1\nmap_Kd skin.png\n")
    (folder / "m.obj").write_text(OBJ)
    return folder / "m.obj"


def _glb(folder: Path, size: tuple[int, int]) -> Path:
    """A .glb whose texture, embedded in its binary chunk, is a PNG of ``size`` (spliced in: no re-encoding)."""
    folder.mkdir(parents=True, exist_ok=True)
    box = trimesh.creation.box()
    box.visual = trimesh.visual.TextureVisuals(uv=np.zeros((len(box.vertices), 2)), image=Image.new("RGB", (4, 4)))
    data = trimesh.Scene(box).export(file_type="glb")
    length = struct.unpack_from("<I", data, 12)[0]
    document, binary = json.loads(data[20:20 + length]), data[28 + length:]
    png = _png(size)
    view = document["bufferViews"][document["images"][0]["bufferView"]]
    view.update(byteOffset=len(binary), byteLength=len(png))
    binary += png + b"\0" * (-len(png) % 4)
    document["buffers"][0]["byteLength"] = len(binary)
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(binary), b"BIN\0") + binary
    (folder / "m.glb").write_bytes(b"glTF" + struct.pack("<II", 2, 12 + len(chunks)) + chunks)
    return folder / "m.glb"


def test_the_limits_name_the_size() -> None:
    assert size_problem(MAX_SIDE, 1) is None and size_problem(4096, 4096) is None
    assert "100000x1" in size_problem(*WIDE) and str(MAX_SIDE) in size_problem(*WIDE)
    assert "12000x12000" in size_problem(*HUGE) and "budget" in size_problem(*HUGE)
    assert size_problem(MAX_PIXELS // 1000 + 1, 1000) is not None
    assert header_problem(io.BytesIO(_png(HUGE))) == size_problem(*HUGE)
    assert header_problem(io.BytesIO(b"not an image")) is None  # decoding errors are the loader's to report


@pytest.mark.parametrize("size", [WIDE, HUGE, (1, 20000)], ids=["wide", "huge", "tall"])
def test_an_oversized_obj_texture_is_refused_from_its_header(tmp_path: Path, size: tuple[int, int]) -> None:
    path = _obj(tmp_path, size)
    start = time.perf_counter()
    with pytest.raises(ModelError) as caught:
        load_model(path)
    elapsed = time.perf_counter() - start
    message = str(caught.value)
    assert message.startswith(f"{path}: ") and "skin.png" in message and f"{size[0]}x{size[1]}" in message
    assert "\n" not in message
    assert elapsed < 1.5, f"refused after {elapsed:.1f} s: the pixels were decoded"  # decoding took 6.6 s


@pytest.mark.parametrize("size", [WIDE, HUGE], ids=["wide", "huge"])
def test_an_oversized_embedded_texture_is_refused(tmp_path: Path, size: tuple[int, int]) -> None:
    path = _glb(tmp_path, size)
    with pytest.raises(ModelError, match=rf"^{path}: .*{size[0]}x{size[1]}"):
        load_model(path)


def test_an_oversized_data_uri_texture_is_refused(tmp_path: Path) -> None:
    files = trimesh.Scene(trimesh.creation.box()).export(file_type="gltf")
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    document = json.loads(files["model.gltf"])
    document["images"] = [{"uri": "data:image/png;base64," + base64.b64encode(_png(WIDE)).decode()}]
    (tmp_path / "model.gltf").write_text(json.dumps(document))
    with pytest.raises(ModelError, match=r"100000x1"):
        load_model(tmp_path / "model.gltf")


def test_a_fitting_texture_still_loads(tmp_path: Path) -> None:
    assert load_model(_obj(tmp_path / "obj", (64, 32))).meshes[0].texture.shape == (32, 64, 4)
    assert load_model(_glb(tmp_path / "glb", (8, 4))).meshes[0].texture.shape == (4, 8, 4)


def test_an_oversized_ramp_is_refused_from_its_header(tmp_path: Path) -> None:
    (tmp_path / "ramp.png").write_bytes(_png(HUGE))
    start = time.perf_counter()
    with pytest.raises(RampError, match=rf"^{tmp_path / 'ramp.png'}: .*12000x12000"):
        load_ramp(tmp_path / "ramp.png")
    assert time.perf_counter() - start < 1.5
