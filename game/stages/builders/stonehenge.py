"""The Stonehenge stage's model: the restored monument (``stonehenge_plan``) on its earthwork and turf.

``python -m game.stages.builders.stonehenge`` writes ``assets/models/stonehenge.glb``. Every stone is its
own seeded rock (no two alike); stones of a kind share one mesh and material, so the file holds a handful of
meshes. The ground is a polar grid, finest across the bank and ditch.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from game.atomic import write_bytes_atomic
from game.paths import MODELS
from game.stages.builders.glb import GlbWriter, Material
from game.stages.builders.noise import ValueNoise3, fbm
from game.stages.builders.rock import Rock, make_rock, merge_rocks
from game.stages.builders.stonehenge_plan import Stone, axis_direction, monument
from game.stages.builders.textures import grass_png, stone_png

DEFAULT_PATH = MODELS / "stonehenge.glb"
SEED = 1986  # the year the site was inscribed as a World Heritage Site
BANK_RADIUS, DITCH_RADIUS, COUNTER_RADIUS = 47.0, 52.5, 57.5
GROUND_RADIUS, HORIZON_RADIUS = 120.0, 600.0
GROUP_COLORS = {  # linear RGBA tints multiplied with the stone texture
    "sarsen_uprights": (0.95, 0.91, 0.82, 1.0), "sarsen_lintels": (0.93, 0.89, 0.80, 1.0),
    "trilithons": (0.97, 0.92, 0.83, 1.0), "bluestones": (0.58, 0.63, 0.70, 1.0),
    "altar": (0.62, 0.70, 0.56, 1.0), "outliers": (0.90, 0.84, 0.72, 1.0),
}


def _bump(x: np.ndarray, centre: float, width: float) -> np.ndarray:
    return np.exp(-(((x - centre) / width) ** 2))


def ground_height(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Terrain height (m): gentle swells, the bank, ditch and outer bank with their entrances, the Avenue."""
    x, z = np.asarray(x, np.float64), np.asarray(z, np.float64)
    r = np.hypot(x, z)
    d = axis_direction()
    along, across = x * d[0] + z * d[1], -x * d[1] + z * d[0]
    phi = np.degrees(np.arctan2(across, along))
    entrance = np.clip((np.abs(phi) - 7.0) / 3.0, 0.0, 1.0) * np.clip((np.abs(phi - 118.0) - 2.0) / 1.5, 0.0, 1.0)
    earthwork = entrance * (0.85 * _bump(r, BANK_RADIUS, 2.6) - 1.2 * _bump(r, DITCH_RADIUS, 2.2)
                            + 0.3 * _bump(r, COUNTER_RADIUS, 1.8))
    avenue = np.clip((along - DITCH_RADIUS) / 4.0, 0.0, 1.0) * (  # the Avenue's banks and ditches, 14 m apart
        0.35 * _bump(np.abs(across), 7.0, 1.1) - 0.3 * _bump(np.abs(across), 8.8, 0.8))
    swell = fbm(ValueNoise3(SEED), np.stack([x / 30.0, np.zeros_like(x), z / 30.0], axis=1), octaves=3)
    flat_centre = np.clip((r - 22.0) / 15.0, 0.08, 1.0)  # near-level inside the ring, so stones sit true
    return earthwork + avenue + 0.45 * swell * flat_centre


def ground_mesh(segments: int = 144) -> Rock:
    """The turf as a polar grid (a centre vertex and rings), uvs in 7 m tiles; a last ring to the horizon."""
    rings = np.concatenate([np.linspace(0.8, 40.0, 22, endpoint=False), np.linspace(40.0, 62.0, 40, endpoint=False),
                            np.linspace(62.0, GROUND_RADIUS, 16), [HORIZON_RADIUS]])
    theta = np.arange(segments) * (2 * np.pi / segments)
    rr, tt = np.meshgrid(rings, theta, indexing="ij")
    x, z = (rr * np.cos(tt)).ravel(), (rr * np.sin(tt)).ravel()
    y = ground_height(x, z)
    y[-segments:] = -2.0  # the horizon ring dips away out of sight
    positions = np.concatenate([[[0.0, float(ground_height(np.zeros(1), np.zeros(1))[0]), 0.0]],
                                np.stack([x, y, z], axis=1)])
    j = np.arange(segments)
    k = (j + 1) % segments
    faces = [np.stack([np.zeros(segments, np.int64), 1 + k, 1 + j], axis=1)]  # the centre fan
    for i in range(len(rings) - 1):
        a, b = 1 + i * segments, 1 + (i + 1) * segments
        faces.append(np.stack([a + j, a + k, b + k], axis=1))
        faces.append(np.stack([a + j, b + k, b + j], axis=1))
    faces = np.concatenate(faces)  # counter-clockwise seen from above: normals up
    uvs = positions[:, [0, 2]] / 7.0
    return Rock(positions, faces, uvs)


def _placement(stone: Stone, ground_y: float) -> np.ndarray:
    c, s = math.cos(stone.yaw), math.sin(stone.yaw)
    m = np.eye(4)
    m[:3, :3] = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    if stone.tilt_deg:
        t = math.radians(stone.tilt_deg)
        m[:3, :3] = m[:3, :3] @ np.array([[1.0, 0.0, 0.0], [0.0, math.cos(t), -math.sin(t)],
                                          [0.0, math.sin(t), math.cos(t)]])
    m[:3, 3] = (stone.x, ground_y + stone.base_y, stone.z)
    return m


def stone_groups(seed: int = SEED) -> dict[str, Rock]:
    """Every stone made and placed, merged per group (group name -> one surface)."""
    rng = np.random.default_rng(seed)
    groups: dict[str, list[Rock]] = {}
    stones = monument(seed)
    ground = ground_height(np.array([s.x for s in stones]), np.array([s.z for s in stones]))
    for stone, gy in zip(stones, ground, strict=True):
        rock = make_rock(rng, stone.size, stone.style).transformed(_placement(stone, float(gy)))
        groups.setdefault(stone.group, []).append(rock)
    return {name: merge_rocks(rocks) for name, rocks in groups.items()}


def build_stonehenge(seed: int = SEED) -> bytes:
    """The whole stage model as .glb bytes."""
    writer = GlbWriter()
    ground = ground_mesh()
    turf = Material("turf", (1.0, 1.0, 0.85, 1.0), grass_png(), roughness=0.95)
    writer.add_node("ground", writer.add_mesh("ground", ground.positions, ground.faces, turf, uvs=ground.uvs))
    texture = stone_png()
    for name, rock in stone_groups(seed).items():
        material = Material(f"stone_{name}", GROUP_COLORS[name], texture)
        writer.add_node(name, writer.add_mesh(name, rock.positions, rock.faces, material, uvs=rock.uvs))
    return writer.to_bytes()


def write_stonehenge(path: Path | str = DEFAULT_PATH, seed: int = SEED) -> Path:
    """Build the monument and write it to ``path`` (atomically)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(path, build_stonehenge(seed))
    return path


if __name__ == "__main__":
    print(write_stonehenge())
