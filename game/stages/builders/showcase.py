"""The toon showcase's model: round things where cel bands and ink read best, each on its own plinth.

``python -m game.stages.builders.showcase`` writes ``assets/models/showcase.glb``: the Utah teapot (left),
a trefoil knot (right) and a lumpy seeded pebble (a noise-displaced sphere, at the back),
on round plinths around a disc floor where the dancer stands at the origin facing +z.
"""

from __future__ import annotations

from pathlib import Path

from game.atomic import write_bytes_atomic
from game.paths import MODELS
from game.stages.builders.glb import GlbWriter, Material
from game.stages.builders.noise import ValueNoise3, fbm
from game.stages.builders.shapes import Surface, cylinder, merge, sphere
from game.stages.builders.teapot import teapot, torus_knot

DEFAULT_PATH = MODELS / "showcase.glb"
SEED = 1975  # the year Martin Newell drew the teapot
PLINTH_HEIGHT = 0.9
TEAPOT_AT, KNOT_AT, BLOB_AT = (-2.4, -0.8), (2.4, -0.8), (0.0, -3.6)


def plinth(x: float, z: float, radius: float = 0.75) -> Surface:
    """A column with a wider foot and cap."""
    return merge([cylinder(radius * 1.2, 0.15, 40, (x, 0.0, z)), cylinder(radius, PLINTH_HEIGHT - 0.3, 40,
                                                                              (x, 0.15, z)),
                  cylinder(radius * 1.15, 0.15, 40, (x, PLINTH_HEIGHT - 0.15, z))])


def pebble(seed: int) -> Surface:
    """An organic blob: an icosphere pushed about by two octaves of seeded noise, squashed a little."""
    shell = sphere(1.0, subdivisions=4)
    lumps = fbm(ValueNoise3(seed), shell.positions * 1.3, octaves=2)
    shell.positions = shell.positions * (1.0 + 0.28 * lumps)[:, None] * [1.0, 0.8, 1.0]
    shell.positions[:, 1] -= shell.positions[:, 1].min()
    return shell


def build_showcase(seed: int = SEED) -> bytes:
    """The showcase scene as .glb bytes."""
    writer = GlbWriter()
    pot = teapot().moved((TEAPOT_AT[0], PLINTH_HEIGHT, TEAPOT_AT[1]), yaw_deg=25.0, scale=0.5)
    knot = torus_knot().moved((KNOT_AT[0], PLINTH_HEIGHT + 0.62, KNOT_AT[1]), scale=0.62)
    blob = pebble(seed).moved((BLOB_AT[0], PLINTH_HEIGHT, BLOB_AT[1]), scale=0.7)
    floor = cylinder(5.5, 0.12, 72, (0.0, -0.12, -1.0))
    plinths = merge([plinth(*TEAPOT_AT), plinth(*KNOT_AT), plinth(*BLOB_AT)])
    parts = (("teapot", pot, (0.90, 0.30, 0.18, 1.0)), ("trefoil_knot", knot, (0.38, 0.36, 0.92, 1.0)),
             ("pebble", blob, (0.96, 0.78, 0.22, 1.0)), ("plinths", plinths, (0.92, 0.90, 0.86, 1.0)),
             ("floor", floor, (0.28, 0.60, 0.62, 1.0)))
    for name, surface, colour in parts:
        writer.add_node(name, writer.add_mesh(name, surface.positions, surface.faces, Material(name, colour, None,
                                                                                              0.4)))
    return writer.to_bytes()


def write_showcase(path: Path | str = DEFAULT_PATH, seed: int = SEED) -> Path:
    """Build the showcase and write it to ``path`` (atomically)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(path, build_showcase(seed))
    return path


if __name__ == "__main__":
    print(write_showcase())
