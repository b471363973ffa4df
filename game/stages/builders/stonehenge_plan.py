"""The plan of the restored Stonehenge: where each stone stands, its size and how it is worked. Pure data.

Figures follow the published plans of the site (metres, rounded): sarsen circle of 30 uprights on a centre
line of radius 15.6 m (33 m outer diameter), 4.1 m tall, with 30 curved lintels on top (4.9 m); five
trilithons in a horseshoe opening to the north-east, rising to the Great Trilithon (7.3 m) at the south-west;
a bluestone circle (about 60 stones, radius 11.8 m) and a horseshoe of 19 bluestones; the Altar Stone lying
before the Great Trilithon; four Station Stones on the Aubrey circle; the Slaughter Stone in the north-east
entrance and the Heel Stone on the axis 77 m out. The ditch (about 110 m across) and bank are in the ground
model (``stonehenge.ground_height``).

Frame: y up, x east, z south (north is -z); the centre of the circle is the origin. The solstice axis runs
from the centre towards azimuth 50 degrees (north-east). Angles ``phi`` are measured from that axis,
positive towards the south-east.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from game.stages.builders.rock import RockStyle

AXIS_AZIMUTH_DEG = 50.0
SARSEN_RADIUS = 15.6
SARSEN_COUNT = 30
UPRIGHT_HEIGHT = 4.1
BURIED = 0.5  # how deep each standing stone is set into the ground
HEEL_DISTANCE = 77.0
BLUESTONE_CIRCLE_RADIUS = 11.8

DRESSED = RockStyle(density=4.3, rounding=0.12, roughness=0.025, bulge=0.07, taper=0.12, lean_deg=1.2)
LINTEL = RockStyle(density=4.3, rounding=0.15, roughness=0.02, bulge=0.04, bend_radius=SARSEN_RADIUS)
TRILITHON_LINTEL = RockStyle(density=3.2, rounding=0.15, roughness=0.025, bulge=0.05)
BLUESTONE = RockStyle(density=4.4, rounding=0.2, roughness=0.035, bulge=0.05, taper=0.25, lean_deg=3.0)
ROUGH = RockStyle(density=3.4, rounding=0.3, roughness=0.07, bulge=0.22, taper=0.3, lean_deg=2.0)
LYING = RockStyle(density=3.0, rounding=0.25, roughness=0.05, bulge=0.08)


@dataclass(frozen=True)
class Stone:
    """One stone: ``group`` names the mesh it joins; it stands at (x, base_y, z), turned ``yaw`` about y."""

    name: str
    group: str
    size: tuple[float, float, float]  # (tangential width x, height y, radial depth z) before yaw
    x: float
    z: float
    base_y: float
    yaw: float  # radians; the stone's local +z faces away from the centre
    style: RockStyle
    tilt_deg: float = 0.0  # a lean towards the centre (the Heel Stone)


def axis_direction() -> np.ndarray:
    """Unit (x, z) vector from the centre along the solstice axis (towards the north-east)."""
    a = math.radians(AXIS_AZIMUTH_DEG)
    return np.array([math.sin(a), -math.cos(a)])


def polar(radius: float, phi_deg: float) -> tuple[float, float, float]:
    """(x, z, yaw) of a point ``radius`` from the centre at angle ``phi`` from the axis, facing outward."""
    d = axis_direction()
    e = np.array([-d[1], d[0]])  # the axis turned 90 degrees clockwise seen from above: south-east
    phi = math.radians(phi_deg)
    x, z = radius * (math.cos(phi) * d + math.sin(phi) * e)
    return float(x), float(z), math.atan2(x, z)


def _standing(name: str, group: str, size: tuple[float, float, float], radius: float, phi: float,
              style: RockStyle, yaw_offset: float = 0.0) -> Stone:
    x, z, yaw = polar(radius, phi)
    w, h, d = size
    return Stone(name, group, (w, h + BURIED, d), x, z, -BURIED, yaw + yaw_offset, style)


def sarsen_circle() -> list[Stone]:
    """The 30 uprights (gap on the axis) and the 30 lintels (one centred over the entrance)."""
    pitch = 360.0 / SARSEN_COUNT
    stones = [_standing(f"sarsen_{i + 1}", "sarsen_uprights", (2.1, UPRIGHT_HEIGHT, 1.1), SARSEN_RADIUS,
                        (i + 0.5) * pitch, DRESSED) for i in range(SARSEN_COUNT)]
    arc = 2 * math.pi * SARSEN_RADIUS / SARSEN_COUNT
    for i in range(SARSEN_COUNT):
        x, z, yaw = polar(SARSEN_RADIUS, (i + 1) * pitch)
        stones.append(Stone(f"lintel_{i + 1}", "sarsen_lintels", (arc - 0.06, 0.8, 1.0), x, z,
                            UPRIGHT_HEIGHT - 0.02, yaw, LINTEL))
    return stones


# (angle from the south-west apex, radius, upright height) of each trilithon; the Great Trilithon first
TRILITHONS = ((0.0, 7.6, 7.3), (-46.0, 8.0, 6.5), (46.0, 8.0, 6.5), (-94.0, 8.6, 6.0), (94.0, 8.6, 6.0))


def trilithons() -> list[Stone]:
    """Five pairs of uprights, each capped by a straight lintel, facing the centre."""
    stones = []
    for k, (psi, radius, height) in enumerate(TRILITHONS):
        width = 2.4 if k == 0 else 2.2
        gap = 0.35
        x, z, yaw = polar(radius, 180.0 + psi)
        tangent = np.array([math.cos(yaw), -math.sin(yaw)])  # local +x in world (x, z)
        for side in (-1, 1):
            ox, oz = (side * (width + gap) / 2) * tangent
            stones.append(Stone(f"trilithon_{k + 1}_{'ab'[side > 0]}", "trilithons", (width, height + BURIED, 1.2),
                                x + ox, z + oz, -BURIED, yaw, DRESSED))
        stones.append(Stone(f"trilithon_{k + 1}_lintel", "trilithons", (2 * width + gap + 0.2, 1.0, 1.15),
                            x, z, height - 0.03, yaw, TRILITHON_LINTEL))
    return stones


def bluestones(rng: np.random.Generator) -> list[Stone]:
    """The bluestone circle (60, a gap on the axis) and the horseshoe of 19 rising to the south-west."""
    stones = []
    for i in range(60):
        phi = 4.0 + i * (352.0 / 59)
        size = (rng.uniform(0.6, 1.0), rng.uniform(1.5, 2.2), rng.uniform(0.45, 0.65))
        stones.append(_standing(f"bluestone_{i + 1}", "bluestones", size, BLUESTONE_CIRCLE_RADIUS
                                + rng.uniform(-0.25, 0.25), phi + rng.uniform(-1.2, 1.2), BLUESTONE,
                                rng.uniform(-0.3, 0.3)))
    for i in range(19):
        psi = -128.0 + i * (256.0 / 18)
        height = 1.8 + 0.6 * math.cos(math.radians(psi) * 0.7)
        radius = 5.6 + 0.9 * abs(psi) / 128.0  # the horseshoe widens towards its open end
        stones.append(_standing(f"horseshoe_{i + 1}", "bluestones", (0.55, height, 0.5), radius, 180.0 + psi,
                                BLUESTONE, rng.uniform(-0.15, 0.15)))
    return stones


def outliers() -> list[Stone]:
    """Altar Stone, Slaughter Stone, Heel Stone and the four Station Stones."""
    stones = []
    x, z, yaw = polar(4.6, 180.0)
    stones.append(Stone("altar_stone", "altar", (4.9, 0.5, 1.0), x, z, -0.1, yaw, LYING))
    x, z, yaw = polar(47.0, 4.0)
    stones.append(Stone("slaughter_stone", "outliers", (6.4, 0.8, 2.1), x, z, -0.3, yaw + 0.5, LYING))
    x, z, yaw = polar(HEEL_DISTANCE, 0.0)
    stones.append(Stone("heel_stone", "outliers", (2.4, 4.7 + BURIED, 2.1), x, z, -BURIED, yaw, ROUGH,
                        tilt_deg=-12.0))
    corner = math.degrees(math.atan2(40.0, 16.5))  # rectangle 80 m x 33 m, short sides along the axis
    for i, phi in enumerate((corner, 180.0 - corner, 180.0 + corner, -corner)):
        height = (1.2, 2.7, 1.3, 2.4)[i]
        stones.append(_standing(f"station_{91 + i}", "outliers", (1.1, height, 0.9), 43.3, phi, ROUGH))
    return stones


def monument(seed: int) -> list[Stone]:
    """Every stone of the monument; ``seed`` varies the bluestones' sizes."""
    return sarsen_circle() + trilithons() + bluestones(np.random.default_rng(seed)) + outliers()
