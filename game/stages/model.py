"""Model import: glTF 2.0 (.gltf/.glb) and OBJ+MTL scene graphs through trimesh, as GL-free arrays.

A model becomes a ``ModelData``: one ``MeshData`` per (node, mesh) pair of the scene graph, each with its
world transform from the graph, its material's base colour and texture, float32 vertex arrays and uint32
triangle indices. Broken input (unreadable file, NaN/inf vertices, out-of-range indices, a texture file
that is missing, a texture over the image limits of ``game.image_limits``, checked from its header before
anything is decoded) raises ``ModelError("<file>: <problem>")``; zero-area triangles are dropped and missing
or broken normals are computed. What is uploaded is float32: positions, texture coordinates and node
transforms must be finite *as float32* (``1e39`` is a finite float64 and an infinite float32). Referenced
files follow the one rule of ``game.paths``.

Conventions: ``uvs`` follow OpenGL (v = 0 at the bottom of the image; trimesh flips glTF's v on load) and
``texture`` is stored like the image file, top row first, so an uploader flips the rows for GL.
"""

from __future__ import annotations

import base64
import binascii
import dataclasses
import io
import json
import struct
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote

import numpy as np

from game.image_limits import header_problem, size_problem
from game.messages import cut, quoted
from game.paths import PathRefused, inside

FORMATS = (".glb", ".gltf", ".obj")
_GLB_MAGIC = b"glTF"
_DEFAULT_COLOR = (0.8, 0.8, 0.8, 1.0)
_FLOAT32_MAX = float(np.finfo(np.float32).max)


class ModelError(Exception):
    """A model file cannot be used; the message names the file and the problem."""


@dataclass
class MeshData:
    """One drawable part of a model: triangles in object space plus the node's world transform."""

    name: str
    positions: np.ndarray  # (N, 3) float32
    normals: np.ndarray  # (N, 3) float32, unit length
    uvs: np.ndarray | None  # (N, 2) float32, OpenGL convention
    indices: np.ndarray  # (M, 3) uint32
    base_color: np.ndarray = field(default_factory=lambda: np.array(_DEFAULT_COLOR))  # (4,) float 0..1
    texture: np.ndarray | None = None  # (H, W, 4) uint8, top row first
    transform: np.ndarray = field(default_factory=lambda: np.eye(4))  # (4, 4) float64, model from mesh
    closed: bool = False  # a closed, outward-wound surface: its back faces can never be seen (is_closed)

    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    @property
    def triangle_count(self) -> int:
        return int(self.indices.shape[0])

    def bounds(self, transform: np.ndarray | None = None) -> np.ndarray:
        """The (2, 3) AABB of the vertices after ``transform @ self.transform``."""
        m = self.transform if transform is None else np.asarray(transform, np.float64) @ self.transform
        points = self.positions.astype(np.float64) @ m[:3, :3].T + m[:3, 3]
        return np.stack([points.min(axis=0), points.max(axis=0)])


@dataclass
class ModelData:
    """Every mesh of one model file."""

    path: Path
    meshes: list[MeshData]

    @property
    def vertex_count(self) -> int:
        return sum(m.vertex_count for m in self.meshes)

    @property
    def triangle_count(self) -> int:
        return sum(m.triangle_count for m in self.meshes)

    def bounds(self) -> np.ndarray:
        """The (2, 3) AABB of all meshes in model space."""
        boxes = np.stack([m.bounds() for m in self.meshes])
        return np.stack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])


def load_model(path: Path | str) -> ModelData:
    """Load a .glb, .gltf or .obj file (with its .mtl and textures) as a whole scene graph."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise ModelError(f"{path}: unsupported model format {suffix or '(none)'!r}; use .glb, .gltf or .obj")
    if not path.is_file():
        raise ModelError(f"{path}: model file not found")
    if suffix == ".obj":
        _check_obj(path)
    else:
        document, binary = _gltf_json(path)
        _check_gltf_references(path, document)
        _check_embedded_images(path, document, binary)
    import trimesh  # heavy import, only when a model is actually loaded

    try:
        scene = trimesh.load(str(path), force="scene", process=False)
    except Exception as exc:  # trimesh raises many types for malformed files
        raise ModelError(f"{path}: cannot be read as {suffix[1:]}: {cut(f'{type(exc).__name__}: {exc}')}") from exc
    meshes = []
    converted: dict[str, MeshData | None] = {}  # per geometry: nodes sharing a mesh share its arrays
    for node in sorted(scene.graph.nodes_geometry, key=str):  # sorted: a stable order whatever the graph
        transform, geometry_name = scene.graph[node]
        geometry = scene.geometry.get(geometry_name)
        if not isinstance(geometry, trimesh.Trimesh):
            continue  # points or lines: nothing to shade
        transform = np.asarray(transform, np.float64)
        if not _fits_float32(transform).all():
            raise ModelError(f"{path}: node {quoted(node)} has a transform that is not finite as float32")
        if geometry_name not in converted:
            converted[geometry_name] = _mesh_data(path, str(geometry_name), geometry)
        part = converted[geometry_name]
        if part is not None:
            meshes.append(dataclasses.replace(part, name=str(node), transform=transform))
    if not meshes:
        raise ModelError(f"{path}: no triangles with area in any mesh")
    return ModelData(path, meshes)


def _mesh_data(path: Path, name: str, mesh) -> MeshData | None:
    """Validate one trimesh mesh and convert it (identity transform); None when no triangle has area."""
    positions = np.asarray(mesh.vertices, np.float64)
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise ModelError(f"{path}: mesh {name!r} has vertices of shape {positions.shape}, expected (N, 3)")
    faces = np.asarray(mesh.faces, np.int64).reshape(-1, 3)
    bad = ~np.isfinite(positions).all(axis=1)
    if bad.any():
        raise ModelError(f"{path}: mesh {quoted(name)} has NaN or infinite coordinates in {int(bad.sum())} of "
                         f"{len(positions)} vertices (first at index {int(np.argmax(bad))})")
    far = ~_fits_float32(positions).all(axis=1)
    if far.any():
        raise ModelError(f"{path}: mesh {quoted(name)} has coordinates beyond the float32 range (|x| > 3.4e38) "
                         f"in {int(far.sum())} of {len(positions)} vertices (first at index {int(np.argmax(far))})")
    if faces.size and (faces.min() < 0 or faces.max() >= len(positions)):
        worst = int(faces.max()) if faces.max() >= len(positions) else int(faces.min())
        raise ModelError(f"{path}: mesh {quoted(name)} has triangle index {worst} out of range for "
                         f"{len(positions)} vertices")
    faces = faces[_face_areas(positions, faces) > _area_epsilon(positions)]
    if not len(faces):
        return None
    uvs, base_color, texture = _material(path, name, mesh)
    return MeshData(
        name=name,
        positions=positions.astype(np.float32),
        normals=_vertex_normals(mesh, positions, faces).astype(np.float32),
        uvs=None if uvs is None else uvs.astype(np.float32),
        indices=faces.astype(np.uint32),
        base_color=base_color,
        texture=texture,
        closed=is_closed(positions, faces),
    )


def _fits_float32(values: np.ndarray) -> np.ndarray:
    """Where ``values`` stay finite once cast to float32, the type every vertex and matrix is uploaded as."""
    return np.isfinite(values) & (np.abs(values) <= _FLOAT32_MAX)


def is_closed(positions: np.ndarray, faces: np.ndarray) -> bool:
    """True when the triangles bound a volume from outside: back faces are hidden by front ones.

    Vertices are welded by position first (a UV or normal seam splits a vertex in the file, not the
    surface). Closed means every edge is used exactly twice, once in each direction (consistent winding),
    and the signed volume is positive (normals point out). Such a mesh may be drawn with back faces culled.
    """
    positions = np.asarray(positions, np.float64)
    faces = np.asarray(faces, np.int64).reshape(-1, 3)
    if len(faces) < 4:
        return False
    extent = float(np.ptp(positions, axis=0).max()) or 1.0
    _, weld = np.unique(np.round(positions / (extent * 1e-7)), axis=0, return_inverse=True)
    welded = weld.reshape(-1)[faces]
    welded = welded[(welded[:, 0] != welded[:, 1]) & (welded[:, 1] != welded[:, 2]) & (welded[:, 0] != welded[:, 2])]
    n = int(weld.max()) + 1
    tails, heads = welded.reshape(-1), welded[:, [1, 2, 0]].reshape(-1)
    forward, backward = np.sort(tails * n + heads), np.sort(heads * n + tails)
    if (forward[1:] == forward[:-1]).any():
        return False  # an edge walked twice in one direction: inconsistent winding or more than two faces
    if not np.array_equal(forward, backward):
        return False  # an edge without its opposite: a hole or border
    a, b, c = (positions[faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->", a, np.cross(b, c))) > 0.0


def _face_areas(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Twice the area of each triangle."""
    a, b, c = (positions[faces[:, i]] for i in range(3))
    return np.linalg.norm(np.cross(b - a, c - a), axis=1)


def _area_epsilon(positions: np.ndarray) -> float:
    """Area below which a triangle counts as degenerate, relative to the mesh's size."""
    extent = float(np.ptp(positions, axis=0).max()) if len(positions) else 0.0
    return max(extent * extent * 1e-12, 1e-30)


def _vertex_normals(mesh, positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The mesh's normals (the file's, or trimesh's average of face normals) with broken ones recomputed.

    A normal is broken when it is NaN, infinite or zero; it is replaced by the area-weighted average of the
    normals of the (non-degenerate) triangles around the vertex.
    """
    normals = np.array(mesh.vertex_normals, np.float64).reshape(positions.shape)
    lengths = np.linalg.norm(normals, axis=1)
    broken = ~np.isfinite(lengths) | (lengths < 1e-12)
    if broken.any():
        computed = np.zeros_like(positions)
        edges = np.cross(positions[faces[:, 1]] - positions[faces[:, 0]],
                         positions[faces[:, 2]] - positions[faces[:, 0]])
        for i in range(3):  # the cross product's length is twice the area: area weighting for free
            np.add.at(computed, faces[:, i], edges)
        normals[broken] = computed[broken]
        lengths[broken] = np.linalg.norm(computed[broken], axis=1)
    unused = lengths < 1e-12  # vertices no triangle uses
    normals[unused] = (0.0, 0.0, 1.0)
    lengths[unused] = 1.0
    return normals / lengths[:, None]


def _material(path: Path, name: str, mesh) -> tuple[np.ndarray | None, np.ndarray, np.ndarray | None]:
    """(uvs, base colour RGBA 0..1, texture image) of a mesh from its PBR or simple (MTL) material."""
    visual = mesh.visual
    material = getattr(visual, "material", None)
    color = np.array(_DEFAULT_COLOR)
    image = None
    if material is not None:
        factor = getattr(material, "baseColorFactor", None)  # glTF PBR
        if factor is None:
            factor = getattr(material, "diffuse", None)  # OBJ Kd (SimpleMaterial)
        if factor is not None:
            color = np.asarray(factor, np.float64) / 255.0
        image = getattr(material, "baseColorTexture", None)
        if image is None:
            image = getattr(material, "image", None)
    elif getattr(visual, "kind", None) in ("vertex", "face"):
        color = np.asarray(visual.main_color, np.float64) / 255.0  # per-vertex colours: their main colour
    uvs = getattr(visual, "uv", None)
    if uvs is not None:
        uvs = np.asarray(uvs, np.float64)
        if uvs.shape != (len(mesh.vertices), 2):
            uvs = None
        elif not _fits_float32(uvs).all():
            raise ModelError(f"{path}: mesh {quoted(name)} has NaN, infinite or beyond-float32 texture coordinates")
    texture = None
    if image is not None and uvs is not None:
        size = getattr(image, "size", None)  # PIL's lazy header: nothing is decoded yet
        problem = size_problem(*size) if isinstance(size, tuple) and len(size) == 2 else None
        if problem is not None:
            raise ModelError(f"{path}: mesh {name!r} has a texture that {problem}")
        try:  # PIL decodes lazily: a damaged embedded image fails only here, with one of many error types
            texture = np.ascontiguousarray(np.asarray(image.convert("RGBA"), np.uint8))
        except Exception as exc:  # OSError, ValueError, SyntaxError, struct.error, ...
            raise ModelError(f"{path}: mesh {quoted(name)} has a texture that cannot be decoded: "
                             f"{cut(f'{type(exc).__name__}: {exc}')}") from exc
    return uvs, color, texture


# ---- reference checks trimesh does not make (it skips missing textures silently) --------------------------


def _inside(base: Path, reference: str, path: Path, what: str) -> Path:
    """``reference`` resolved against ``base``; refused (the rule of ``game.paths``) if it leaves ``base``."""
    try:
        return inside(base, reference, "the model's folder")
    except PathRefused as refused:
        raise ModelError(f"{path}: {what} {quoted(reference, 80)} {refused}") from None


def _check_file(base: Path, reference: str, path: Path, what: str, image: bool) -> None:
    target = _inside(base, reference, path, what)
    try:
        found = target.is_file()
    except OSError:  # e.g. a name too long for the file system
        found = False
    if not found:
        raise ModelError(f"{path}: {what} {quoted(reference, 80)} not found")
    if image:
        from PIL import Image

        problem = header_problem(target)
        if problem is not None:
            raise ModelError(f"{path}: {what} {reference!r} {problem}")
        try:
            with Image.open(target) as img:
                img.verify()
        except Exception as exc:
            raise ModelError(f"{path}: {what} {quoted(reference, 80)} is not a readable image: "
                             f"{cut(str(exc))}") from exc


def _gltf_json(path: Path) -> tuple[dict, bytes]:
    """The JSON part of a .gltf or .glb file, and a .glb's binary chunk (empty when there is none)."""
    data = path.read_bytes()
    binary = b""
    try:
        if path.suffix.lower() == ".glb":
            if len(data) < 20 or data[:4] != _GLB_MAGIC:
                raise ValueError("not a binary glTF file (bad header)")
            length, kind = struct.unpack_from("<I4s", data, 12)
            if kind != b"JSON":
                raise ValueError("first chunk is not JSON")
            data, rest = data[20:20 + length], data[20 + length:]
            if len(rest) >= 8 and rest[4:8] == b"BIN\0":
                binary = rest[8:8 + struct.unpack_from("<I", rest)[0]]
        document = json.loads(data)
    except (ValueError, UnicodeDecodeError, struct.error) as exc:
        raise ModelError(f"{path}: cannot be read as glTF: {cut(str(exc))}") from exc
    except RecursionError:
        raise ModelError(f"{path}: cannot be read as glTF: the JSON is nested too deeply") from None
    if not isinstance(document, dict):
        raise ModelError(f"{path}: cannot be read as glTF: the JSON is not an object")
    return document, binary


def _check_gltf_references(path: Path, document: dict) -> None:
    """External buffers and images named by URI must exist inside the model's folder."""
    for key, what, image in (("buffers", "buffer", False), ("images", "texture", True)):
        for entry in document.get(key) or []:
            uri = entry.get("uri") if isinstance(entry, dict) else None
            if isinstance(uri, str) and not uri.startswith("data:"):
                _check_file(path.parent, unquote(uri), path, what, image)


def _check_embedded_images(path: Path, document: dict, binary: bytes) -> None:
    """Images inside a glTF file (data: URIs, views of the .glb's binary chunk) within the image limits,
    read from their headers; images trimesh cannot open are left to it."""
    views = document.get("bufferViews")
    views = views if isinstance(views, list) else []
    for index, entry in enumerate(document.get("images") or []):
        blob = _embedded_image(entry, views, binary)
        problem = None if blob is None else header_problem(io.BytesIO(blob))
        if problem is not None:
            raise ModelError(f"{path}: embedded texture {index} {problem}")


def _embedded_image(entry: object, views: list, binary: bytes) -> bytes | None:
    """The bytes of one glTF image held in the file itself, or None (an external file, or not found)."""
    if not isinstance(entry, dict):
        return None
    uri, view = entry.get("uri"), entry.get("bufferView")
    if isinstance(uri, str):
        head, _, data = uri.partition(",")
        if not (head.startswith("data:") and head.endswith(";base64")):
            return None
        try:
            return base64.b64decode(data)
        except (ValueError, binascii.Error):
            return None
    if type(view) is int and 0 <= view < len(views) and isinstance(views[view], dict):
        start, length = views[view].get("byteOffset", 0), views[view].get("byteLength", 0)
        if type(start) is int and type(length) is int and start >= 0 and views[view].get("buffer", 0) == 0:
            return binary[start:start + max(length, 0)]
    return None


def _check_obj(path: Path) -> None:
    """Face indices in range, and every material library and diffuse texture present."""
    counts = {"v": 0, "vt": 0, "vn": 0}
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ModelError(f"{path}: cannot read: {cut(str(exc))}") from exc
    libraries = []
    for number, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts:
            continue
        head = parts[0]
        if head == "v" and len(parts) < 4:
            raise ModelError(f"{path}: line {number}: a vertex needs x, y and z, got {quoted(line.strip())}")
        if head in counts:
            counts[head] += 1
        elif head == "f":
            _check_face(path, number, parts[1:], counts)
        elif head == "mtllib":
            libraries.append(line.split(None, 1)[1].strip() if len(parts) > 1 else "")
    # trimesh loads the library named after the first "mtllib" anywhere in the text (even in a comment),
    # up to that line's end: refuse that one too if it leaves the folder (its own resolver falls back to the
    # bare file name, which would load a different file than the one named)
    first = text.find("mtllib")
    if first >= 0:
        line_end = text.find("\n", first)
        loaded = text[first + 6:line_end if line_end >= 0 else len(text)].strip()
        if loaded:
            _inside(path.parent, loaded, path, "material library")
    for library in libraries:
        _check_file(path.parent, library, path, "material library", image=False)
        mtl = _inside(path.parent, library, path, "material library")
        for line in mtl.read_text(encoding="utf-8", errors="replace").splitlines():
            parts = line.split(None, 1)
            if len(parts) == 2 and parts[0].lower() == "map_kd":  # trimesh matches the key in any case
                # the whole rest of the line is the file name (it may contain spaces), as trimesh reads it;
                # options such as "-s 2 2 1" would be read as part of the name, so say so instead
                name = parts[1].strip()
                if name.startswith("-"):
                    raise ModelError(f"{path}: texture options are not supported in {mtl.name} "
                                     f"({quoted('map_Kd ' + name)}); give just the file name")
                _check_file(mtl.parent, name, path, f"texture (in {mtl.name})", image=True)


def _check_face(path: Path, number: int, corners: list[str], counts: dict[str, int]) -> None:
    """One ``f`` line: each ``v/vt/vn`` index is 1-based, or negative counting back from the last."""
    if len(corners) < 3:
        raise ModelError(f"{path}: line {number}: a face needs at least 3 vertices, got {len(corners)}")
    for corner in corners:
        for value, kind in zip(corner.split("/"), ("v", "vt", "vn"), strict=False):
            if not value:
                continue
            try:
                index = int(value)
            except ValueError:
                raise ModelError(f"{path}: line {number}: bad face index {quoted(value)}") from None
            available = counts[kind]
            if index == 0 or index > available or index < -available:
                noun = {"v": "vertex", "vt": "texture coordinate", "vn": "normal"}[kind]
                shown = str(index) if len(str(value)) <= 20 else quoted(value)
                raise ModelError(f"{path}: line {number}: face refers to {noun} {shown} but only "
                                 f"{available} are defined before it")
