"""The campus stage's models: a university quad ringed by buildings, for the toon effect.

``campus.glb`` holds what gets ink outlines: a library with portico, pediment and dome (north), a fan-shaped
lecture theatre (east), an office tower (west), a round lecture hall and a gabled teaching block (south),
and trees (three seeded variants, shared meshes placed by nodes). ``campus_ground.glb`` holds the flat
things drawn without outlines: the ground, lawns and paths. The dancer stands on the round plaza at the
origin, on the plaza's top (``PLAZA_TOP``). Units are metres, y up, x east, z south.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from game.atomic import write_bytes_atomic
from game.paths import MODELS
from game.stages.builders.glb import GlbWriter, Material
from game.stages.builders.noise import ValueNoise3
from game.stages.builders.shapes import (
    Surface,
    box,
    cap,
    cylinder,
    dome,
    gable_roof,
    merge,
    rect,
    sphere,
    walls,
)
from game.stages.builders.textures import brick_png, concrete_png, sandstone_png

MODEL_DIR = MODELS
SEED = 2006
STOREY = 3.6
ROOF_GREY = (0.36, 0.38, 0.44, 1.0)
SLATE = (0.30, 0.32, 0.40, 1.0)
COPPER = (0.38, 0.66, 0.58, 1.0)
WHITE = (0.94, 0.92, 0.86, 1.0)
PLAZA_TOP = 0.07  # the round plaza's top (m), above the paths' (0.04) and lawns' (0.05): the dancer stands there


def _block(footprint: list[tuple[float, float]], height: float, bay: float = 3.0) -> tuple[Surface, Surface]:
    """(textured walls, flat roof) of a prism."""
    return walls(footprint, 0.0, height, bay, STOREY), cap(footprint, height)


def library() -> dict[str, Surface]:
    """A sandstone hall, portico of eight columns with a pediment, and a copper dome."""
    body_walls, body_roof = _block(rect(0.0, -36.0, 42.0, 18.0), 12.0, 3.5)
    columns = [cylinder(0.55, 9.0, 16, (x, 1.0, -25.6)) for x in np.linspace(-10.5, 10.5, 8)]
    steps = [box((26.0 - 1.2 * i, 0.34, 3.6 - 0.8 * i), (0.0, 0.17 + 0.34 * i, -25.0 + 0.4 * i)) for i in range(3)]
    entablature = box((25.0, 1.2, 4.2), (0.0, 10.6, -25.7))
    pediment = gable_roof(25.0, 4.2, 3.0, 11.2, (0.0, -25.7), overhang=0.3)  # its gable end faces the quad
    drum = cylinder(7.0, 2.5, 40, (0.0, 12.0, -36.0))
    return {"library_walls": body_walls, "library_stone": merge([body_roof, entablature, pediment, *steps, *columns,
                                                                 drum]),
            "library_dome": dome(7.0, (0.0, 14.5, -36.0), rings=12, sections=40)}


def _ridge_along_x(width: float, depth: float, rise: float, base_y: float, centre: tuple[float, float]) -> Surface:
    """A gable roof whose ridge runs along x (the pediment over a portico facing +z)."""
    roof = gable_roof(depth, width, rise, base_y, (0.0, 0.0), overhang=0.3)
    return roof.moved((centre[0], 0.0, centre[1]), yaw_deg=90.0)


def lecture_theatre() -> dict[str, Surface]:
    """A fan-shaped brick theatre, narrow end to the quad, its roof rising towards the back."""
    plan = [(24.0, -7.0), (42.0, -15.0), (42.0, 15.0), (24.0, 7.0)]  # narrow front at x = 24
    body = walls(plan, 0.0, 9.0, 3.0, STOREY)
    front, back = 7.0, 12.0
    roof_points = np.array([[x, front + (back - front) * (x - 24.0) / 18.0, z] for x, z in plan])
    high = body.positions[:, 1] > 1.0
    body.positions[high, 1] = np.interp(body.positions[high, 0], [24.0, 42.0], [front, back])
    body.uvs[high, 1] = body.positions[high, 1] / STOREY
    roof = Surface(roof_points, np.array([[0, 2, 1], [0, 3, 2]]))
    canopy = box((3.0, 0.4, 10.0), (22.5, 3.8, 0.0))
    return {"theatre_walls": body, "theatre_roof": merge([roof, canopy])}


def office_tower() -> dict[str, Surface]:
    """An eight-storey concrete office block with a plant room on its flat roof."""
    tower_walls, tower_roof = _block(rect(-33.0, -4.0, 14.0, 20.0), 8 * STOREY, 2.5)
    wing_walls, wing_roof = _block(rect(-29.0, 13.0, 22.0, 10.0), 3 * STOREY, 2.5)
    plant = box((6.0, 2.4, 8.0), (-33.0, 8 * STOREY + 1.2, -4.0))
    return {"office_walls": merge([tower_walls, wing_walls]), "office_roof": merge([tower_roof, wing_roof, plant])}


def south_halls() -> dict[str, Surface]:
    """A round lecture hall with a conical roof and an L-shaped gabled teaching block."""
    sides = 36
    ring = [(10.0 * math.cos(2 * math.pi * i / sides) - 8.0, 10.0 * math.sin(2 * math.pi * i / sides) + 38.0)
            for i in range(sides)]
    rotunda = walls(ring, 0.0, 8.0, 3.0, STOREY)
    cone = cylinder(10.8, 5.0, sides, (-8.0, 8.0, 38.0), top_radius=0.6)
    block_a, _ = _block(rect(22.0, 30.0, 10.0, 24.0), 2 * STOREY)
    block_b, _ = _block(rect(31.0, 22.0, 12.0, 8.0), 2 * STOREY)
    roofs = [gable_roof(10.0, 24.0, 3.5, 2 * STOREY, (22.0, 30.0)),
             _ridge_along_x(12.0, 8.0, 2.6, 2 * STOREY, (31.0, 22.0))]
    return {"rotunda_walls": merge([rotunda, block_a, block_b]), "rotunda_roof": cone, "block_roof": merge(roofs)}


def tree(seed: int) -> tuple[Surface, Surface]:
    """(trunk, crown) of one tree: a tapered trunk and a lumpy crown displaced by seeded noise."""
    rng = np.random.default_rng(seed)
    height = rng.uniform(3.0, 4.2)
    trunk = cylinder(0.28, height + 0.8, 10, (0.0, 0.0, 0.0), top_radius=0.16)
    crown = sphere(1.0, (0.0, 0.0, 0.0), subdivisions=3)
    noise = ValueNoise3(seed)
    lumps = noise(crown.positions * 1.6 + rng.uniform(0, 50, 3))
    radius = rng.uniform(2.0, 2.8)
    crown.positions = crown.positions * (radius * (1.0 + 0.22 * lumps))[:, None] * [1.0, 1.15, 1.0]
    crown.positions[:, 1] += height + radius * 0.8
    return trunk, crown


def tree_spots() -> list[tuple[float, float, float]]:
    """(x, z, yaw) of each tree: two rows along the quad's east and west sides and a few by the paths."""
    spots = [(side * 17.5, z, 37.0 * i) for i, z in enumerate(np.linspace(-14.0, 16.0, 5)) for side in (-1, 1)]
    spots += [(-15.0, -21.0, 10.0), (15.0, -21.0, 80.0), (7.0, 24.0, 150.0), (-20.0, 26.0, 200.0),
              (44.0, -22.0, 20.0), (-46.0, 24.0, 60.0), (5.0, 50.0, 120.0), (-26.0, -30.0, 300.0)]
    return spots


def ground_parts() -> dict[str, Surface]:
    """The ground plane, the quad's lawns and the paths (with the round plaza)."""
    ground = cap(rect(0.0, 0.0, 400.0, 400.0), -0.02)
    lawns = [box((15.0, 0.1, 14.0), (sx * 8.5, 0.0, sz * 9.0)) for sx in (-1, 1) for sz in (-1, 1)]
    paths = [box((2.0, 0.08, 40.0), (0.0, 0.0, 0.0)), box((44.0, 0.08, 2.0), (0.0, 0.0, 0.0)),
             box((26.0, 0.08, 3.0), (0.0, 0.0, -21.5)), box((3.0, 0.08, 22.0), (-20.5, 0.0, 0.0)),
             box((3.0, 0.08, 22.0), (20.5, 0.0, 0.0)), box((3.0, 0.08, 12.0), (0.0, 0.0, 24.0))]
    # the round plaza: a low dais over the paths and lawns (its top at PLAZA_TOP), flat on top: a smooth
    # cylinder's shared rim normals shaded its top in a dark crescent
    ring = [(4.5 * math.cos(a), 4.5 * math.sin(a)) for a in np.arange(40) * (2 * math.pi / 40)]
    plaza = merge([walls(ring, PLAZA_TOP - 0.1, PLAZA_TOP, 1.0, 1.0), cap(ring, PLAZA_TOP)])
    return {"ground": ground, "lawns": merge(lawns), "paths": merge([*paths, plaza])}


def _add(writer: GlbWriter, name: str, surface: Surface, material: Material) -> None:
    uvs = surface.uvs if material.texture_png is not None else None
    writer.add_node(name, writer.add_mesh(name, surface.positions, surface.faces, material, uvs=uvs))


def build_campus() -> bytes:
    """The buildings and trees as .glb bytes."""
    writer = GlbWriter()
    textured = {"library_walls": Material("sandstone", (1.0, 1.0, 1.0, 1.0), sandstone_png()),
                "theatre_walls": Material("brick", (1.0, 1.0, 1.0, 1.0), brick_png()),
                "rotunda_walls": Material("brick", (1.0, 1.0, 1.0, 1.0), brick_png()),
                "office_walls": Material("concrete", (1.0, 1.0, 1.0, 1.0), concrete_png())}
    plain = {"library_stone": Material("portland_stone", WHITE), "library_dome": Material("copper", COPPER),
             "theatre_roof": Material("roof_grey", ROOF_GREY), "office_roof": Material("roof_grey", ROOF_GREY),
             "rotunda_roof": Material("slate", SLATE), "block_roof": Material("slate", SLATE)}
    parts = {**library(), **lecture_theatre(), **office_tower(), **south_halls()}
    for name, surface in parts.items():
        _add(writer, name, surface, textured.get(name) or plain[name])
    bark, leaves = Material("bark", (0.40, 0.27, 0.16, 1.0)), Material("leaves", (0.30, 0.58, 0.22, 1.0))
    kinds = []
    for k in range(3):
        trunk, crown = tree(SEED + k)
        kinds.append((writer.add_mesh(f"tree_{k}_trunk", trunk.positions, trunk.faces, bark),
                      writer.add_mesh(f"tree_{k}_crown", crown.positions, crown.faces, leaves)))
    for n, (x, z, yaw) in enumerate(tree_spots()):
        c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
        matrix = np.array([[c, 0.0, s, x], [0.0, 1.0, 0.0, 0.0], [-s, 0.0, c, z], [0.0, 0.0, 0.0, 1.0]])
        trunk_mesh, crown_mesh = kinds[n % 3]
        writer.add_node(f"tree_{n}_trunk", trunk_mesh, matrix)
        writer.add_node(f"tree_{n}_crown", crown_mesh, matrix)
    return writer.to_bytes()


def build_campus_ground() -> bytes:
    """The ground, lawns and paths as .glb bytes."""
    writer = GlbWriter()
    colours = {"ground": (0.42, 0.62, 0.30, 1.0), "lawns": (0.36, 0.70, 0.32, 1.0), "paths": (0.80, 0.76, 0.68, 1.0)}
    for name, surface in ground_parts().items():
        _add(writer, name, surface, Material(name, colours[name]))
    return writer.to_bytes()


def write_campus(directory: Path | str = MODEL_DIR) -> list[Path]:
    """Write ``campus.glb`` and ``campus_ground.glb`` into ``directory``."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, build in (("campus.glb", build_campus), ("campus_ground.glb", build_campus_ground)):
        write_bytes_atomic(directory / name, build())
        paths.append(directory / name)
    return paths


if __name__ == "__main__":
    print(*write_campus(), sep="\n")
