"""A small, deterministic binary glTF (.glb) writer for the generated models.

Compact by construction: float32 positions and texture coordinates, uint16 indices when a mesh has fewer
than 65,536 vertices (uint32 otherwise), no normals unless given (the loader computes smooth ones from the
faces, and a flat-shaded part is written with its own vertices per face), one embedded PNG per distinct
image, and meshes shared between nodes. The same input always gives the same bytes: JSON keys in a fixed
order, buffers aligned to 4 bytes and padded with zeros.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass

import numpy as np

_FLOAT, _USHORT, _UINT = 5126, 5123, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_REPEAT, _LINEAR, _LINEAR_MIPMAP_LINEAR = 10497, 9729, 9987


@dataclass(frozen=True)
class Material:
    """A PBR material: linear RGBA base colour, optional PNG texture (bytes) multiplied with it."""

    name: str
    color: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 1.0)
    texture_png: bytes | None = None
    roughness: float = 0.8


class GlbWriter:
    """Collects materials, meshes and nodes, then writes them as one .glb (see :meth:`to_bytes`)."""

    def __init__(self) -> None:
        self._binary = bytearray()
        self._views: list[dict] = []
        self._accessors: list[dict] = []
        self._materials: list[dict] = []
        self._material_ids: dict[Material, int] = {}
        self._images: dict[bytes, int] = {}
        self._meshes: list[dict] = []
        self._nodes: list[dict] = []

    def _view(self, data: bytes, target: int | None) -> int:
        self._binary.extend(b"\0" * (-len(self._binary) % 4))
        view = {"buffer": 0, "byteOffset": len(self._binary), "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self._binary.extend(data)
        self._views.append(view)
        return len(self._views) - 1

    def _accessor(self, array: np.ndarray, kind: str, component: int, target: int, bounds: bool = False) -> int:
        accessor = {"bufferView": self._view(array.tobytes(), target), "componentType": component,
                    "count": int(array.shape[0]), "type": kind}
        if bounds:
            accessor["min"] = [float(v) for v in array.min(axis=0)]
            accessor["max"] = [float(v) for v in array.max(axis=0)]
        self._accessors.append(accessor)
        return len(self._accessors) - 1

    def _material(self, material: Material) -> int:
        if material in self._material_ids:
            return self._material_ids[material]
        pbr: dict = {"baseColorFactor": [round(float(c), 6) for c in material.color], "metallicFactor": 0.0,
                     "roughnessFactor": float(material.roughness)}
        if material.texture_png is not None:
            if material.texture_png not in self._images:
                self._images[material.texture_png] = self._view(material.texture_png, None)
            pbr["baseColorTexture"] = {"index": list(self._images).index(material.texture_png)}
        self._materials.append({"name": material.name, "pbrMetallicRoughness": pbr})
        self._material_ids[material] = len(self._materials) - 1
        return self._material_ids[material]

    def add_mesh(self, name: str, positions: np.ndarray, faces: np.ndarray, material: Material,
                 uvs: np.ndarray | None = None, normals: np.ndarray | None = None) -> int:
        """Add one mesh (uvs in OpenGL convention, v = 0 at the image bottom); returns its index."""
        positions = np.ascontiguousarray(positions, np.float32).reshape(-1, 3)
        faces = np.asarray(faces).reshape(-1, 3)
        if faces.size and (faces.min() < 0 or faces.max() >= len(positions)):
            raise ValueError(f"mesh {name!r}: face index out of range for {len(positions)} vertices")
        small = len(positions) < 65536
        index_array = np.ascontiguousarray(faces.reshape(-1), np.uint16 if small else np.uint32)
        attributes = {"POSITION": self._accessor(positions, "VEC3", _FLOAT, _ARRAY_BUFFER, bounds=True)}
        if normals is not None:
            attributes["NORMAL"] = self._accessor(np.ascontiguousarray(normals, np.float32), "VEC3", _FLOAT,
                                                  _ARRAY_BUFFER)
        if uvs is not None:
            gltf_uv = np.asarray(uvs, np.float64).copy()
            gltf_uv[:, 1] = 1.0 - gltf_uv[:, 1]  # glTF's v runs down the image
            attributes["TEXCOORD_0"] = self._accessor(np.ascontiguousarray(gltf_uv, np.float32), "VEC2", _FLOAT,
                                                      _ARRAY_BUFFER)
        indices = self._accessor(index_array, "SCALAR", _USHORT if small else _UINT, _ELEMENT_ARRAY_BUFFER)
        primitive = {"attributes": attributes, "indices": indices, "material": self._material(material)}
        self._meshes.append({"name": name, "primitives": [primitive]})
        return len(self._meshes) - 1

    def add_node(self, name: str, mesh: int, matrix: np.ndarray | None = None) -> None:
        """Place mesh ``mesh`` with a 4x4 world transform (default identity); meshes may be placed often."""
        node: dict = {"name": name, "mesh": mesh}
        if matrix is not None and not np.allclose(matrix, np.eye(4)):
            node["matrix"] = [round(float(v), 7) for v in np.asarray(matrix, np.float64).T.reshape(-1)]
        self._nodes.append(node)

    def to_bytes(self) -> bytes:
        """The .glb file: a JSON chunk and a BIN chunk."""
        self._binary.extend(b"\0" * (-len(self._binary) % 4))
        document: dict = {"asset": {"version": "2.0", "generator": "cam2dance builders"},
                          "scene": 0, "scenes": [{"nodes": list(range(len(self._nodes)))}],
                          "nodes": self._nodes, "meshes": self._meshes, "materials": self._materials,
                          "accessors": self._accessors, "bufferViews": self._views,
                          "buffers": [{"byteLength": len(self._binary)}]}
        if self._images:
            document["images"] = [{"bufferView": view, "mimeType": "image/png"} for view in self._images.values()]
            document["samplers"] = [{"magFilter": _LINEAR, "minFilter": _LINEAR_MIPMAP_LINEAR,
                                     "wrapS": _REPEAT, "wrapT": _REPEAT}]
            document["textures"] = [{"sampler": 0, "source": i} for i in range(len(self._images))]
        text = json.dumps(document, separators=(",", ":")).encode("utf-8")
        text += b" " * (-len(text) % 4)
        binary = bytes(self._binary)
        total = 12 + 8 + len(text) + 8 + len(binary)
        return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(text), b"JSON") + text
                + struct.pack("<I4s", len(binary), b"BIN\0") + binary)
