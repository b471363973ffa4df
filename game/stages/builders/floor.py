"""The bundled "simple" stage's model: a dance floor of coloured tiles, low pillars and two speakers.

Deterministic (no randomness), so re-running the generator rewrites the same file:
``python -m game.stages.builders.floor`` writes ``assets/models/simple_floor.glb``. Units are metres,
y is up, the floor's top is at y = 0 and the dancer stands at the origin facing +z (the camera).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh
from PIL import Image

from game.atomic import write_bytes_atomic
from game.paths import MODELS

DEFAULT_PATH = MODELS / "simple_floor.glb"
TILE = 1.0  # tile pitch, metres
GRID = 6  # tiles per side
TILE_COLORS = (  # RGBA 0..255: the disco palette, assigned in a diagonal pattern
    (235, 60, 150, 255), (40, 200, 230, 255), (250, 210, 50, 255), (90, 80, 230, 255))
BASE_COLOR = (50, 50, 58, 255)
PILLAR_COLOR = (200, 200, 210, 255)
CAP_COLOR = (255, 140, 40, 255)
CABINET_COLOR = (30, 30, 34, 255)


def _flat(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """Give every face its own vertices so boxes get crisp per-face normals."""
    mesh = mesh.copy()
    mesh.unmerge_vertices()
    return mesh


def _colored(mesh: trimesh.Trimesh, rgba: tuple[int, ...]) -> trimesh.Trimesh:
    mesh.visual = trimesh.visual.TextureVisuals(
        material=trimesh.visual.material.PBRMaterial(baseColorFactor=rgba, metallicFactor=0.0,
                                                     roughnessFactor=0.6))
    return mesh


def _tiles(color_index: int) -> trimesh.Trimesh:
    """All tiles of one palette colour as one mesh (slightly inset so the dark base shows as grout)."""
    boxes = []
    half = GRID * TILE / 2
    for i in range(GRID):
        for j in range(GRID):
            if (i + 2 * j) % len(TILE_COLORS) != color_index:
                continue
            center = (-half + (i + 0.5) * TILE, -0.025, -half + (j + 0.5) * TILE)  # tops at y = 0
            boxes.append(trimesh.creation.box((TILE * 0.94, 0.05, TILE * 0.94),
                                              trimesh.transformations.translation_matrix(center)))
    return _colored(_flat(trimesh.util.concatenate(boxes)), TILE_COLORS[color_index])


def grille_image(width: int = 64, height: int = 128) -> Image.Image:
    """A speaker front: dark grille with a woofer and a tweeter drawn as shaded rings."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float64) + 0.5
    image = np.full((height, width, 3), 40.0)
    for cy, radius in ((0.68 * height, 0.40 * width), (0.25 * height, 0.20 * width)):
        r = np.hypot(x - width / 2, y - cy) / radius
        cone = r < 1.0
        image[cone] = (70 + 90 * r[cone, None]) * np.array([1.0, 1.0, 1.05])  # cone brightens to its rim
        image[(r > 0.93) & (r < 1.0)] = (170, 170, 175)  # surround
        image[r < 0.25] = (25, 25, 28)  # dust cap
    rgba = np.dstack([np.clip(image, 0, 255), np.full((height, width), 255.0)]).astype(np.uint8)
    return Image.fromarray(rgba, "RGBA")


def _speaker_front(size: tuple[float, float]) -> trimesh.Trimesh:
    """A textured quad facing +z, for the front of a speaker cabinet."""
    w, h = size
    vertices = np.array([[-w / 2, 0, 0], [w / 2, 0, 0], [w / 2, h, 0], [-w / 2, h, 0]], np.float64)
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float64)  # OpenGL convention: v = 0 at the bottom
    mesh = trimesh.Trimesh(vertices, [[0, 1, 2], [0, 2, 3]], process=False)
    mesh.visual = trimesh.visual.TextureVisuals(uv=uv, material=trimesh.visual.material.PBRMaterial(
        baseColorFactor=(255, 255, 255, 255), baseColorTexture=grille_image(), metallicFactor=0.0))
    return mesh


def _place(scene: trimesh.Scene, mesh: trimesh.Trimesh, name: str, transforms: list[np.ndarray]) -> None:
    """One shared mesh, instanced by one scene-graph node per transform (``name_0``, ``name_1``, ...)."""
    scene.add_geometry(mesh, geom_name=name, node_name=f"{name}_0", transform=transforms[0])
    for n, transform in enumerate(transforms[1:], start=1):
        scene.graph.update(frame_from=scene.graph.base_frame, frame_to=f"{name}_{n}", matrix=transform,
                           geometry=name)


def build_simple_floor() -> trimesh.Scene:
    """The floor scene: base, tiles, four pillars and two speakers, with shared meshes placed by nodes."""
    translation = trimesh.transformations.translation_matrix
    scene = trimesh.Scene()
    half = GRID * TILE / 2
    # the base's top is 5 cm below the tiles' (y = 0): coplanar faces would z-fight
    base = trimesh.creation.box((GRID * TILE + 0.6, 0.2, GRID * TILE + 0.6), translation((0, -0.15, 0)))
    scene.add_geometry(_colored(_flat(base), BASE_COLOR), geom_name="base", node_name="base")
    for k in range(len(TILE_COLORS)):
        scene.add_geometry(_tiles(k), geom_name=f"tiles_{k}", node_name=f"tiles_{k}")
    pillar = _colored(trimesh.creation.cylinder(radius=0.22, height=0.7, sections=24).smooth_shaded,
                      PILLAR_COLOR)
    pillar.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, (1, 0, 0)) @ translation(
        (0, 0, 0.35)))  # stand it up, base on y = 0
    cap = _colored(_flat(trimesh.creation.box((0.5, 0.08, 0.5), translation((0, 0.74, 0)))), CAP_COLOR)
    corner = half + 0.05
    corners = [translation((sx * corner, 0.0, sz * corner)) for sx in (-1, 1) for sz in (-1, 1)]
    _place(scene, pillar, "pillar", corners)
    _place(scene, cap, "pillar_cap", corners)
    cabinet = _colored(_flat(trimesh.creation.box((0.7, 1.2, 0.55), translation((0, 0.6, 0)))), CABINET_COLOR)
    front = _speaker_front((0.62, 1.12))
    front.apply_translation((0, 0.04, 0.281))  # 6 mm in front of the cabinet's face: closer would z-fight
    rotation = trimesh.transformations.rotation_matrix
    speakers = [translation((sx * (half - 0.9), 0.0, -half + 0.6)) @ rotation(-sx * np.radians(20), (0, 1, 0))
                for sx in (-1, 1)]  # toed in towards the dancer
    _place(scene, cabinet, "speaker_cabinet", speakers)
    _place(scene, front, "speaker_front", speakers)
    return scene


def write_simple_floor(path: Path | str = DEFAULT_PATH) -> Path:
    """Build the floor and write it as a binary glTF (with normals) to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(path, build_simple_floor().export(file_type="glb", include_normals=True))
    return path


if __name__ == "__main__":
    print(write_simple_floor())
