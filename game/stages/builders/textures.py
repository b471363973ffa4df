"""Procedural, tileable PNG textures for the generated stages (stone, grass, building facades).

Each texture is made from a fixed seed and encoded with fixed PNG settings, so its bytes never change. The
same bytes are embedded in the models and written to ``assets/textures/`` (``write_textures``).
"""

from __future__ import annotations

import io
from collections.abc import Callable
from pathlib import Path

import numpy as np
from PIL import Image

from game.atomic import write_bytes_atomic
from game.paths import TEXTURES
from game.stages.builders.noise import tileable_noise

TEXTURE_DIR = TEXTURES


def png_bytes(rgb: np.ndarray) -> bytes:
    """An (H, W, 3) float image in 0..1 (or uint8) encoded as an RGB PNG with fixed settings."""
    if rgb.dtype != np.uint8:
        rgb = np.round(np.clip(rgb, 0.0, 1.0) * 255.0).astype(np.uint8)
    buffer = io.BytesIO()
    Image.fromarray(rgb, "RGB").save(buffer, format="PNG", optimize=False, compress_level=9)
    return buffer.getvalue()


def _mix(a: tuple[float, ...], b: tuple[float, ...], t: np.ndarray) -> np.ndarray:
    return np.asarray(a)[None, None, :] * (1.0 - t[..., None]) + np.asarray(b)[None, None, :] * t[..., None]


def stone_png(size: int = 128) -> bytes:
    """Weathered sarsen: grey-buff grain with pale lichen blotches (tinted per stone by the material)."""
    rng = np.random.default_rng(1001)
    grain = tileable_noise(rng, size, beta=1.2)
    mottle = tileable_noise(rng, size, beta=2.6)
    lichen = np.clip((tileable_noise(rng, size, beta=3.0) - 0.62) * 6.0, 0.0, 1.0)
    base = _mix((0.55, 0.53, 0.49), (0.86, 0.84, 0.79), 0.55 * mottle + 0.45 * grain)
    return png_bytes(base * (1.0 - 0.5 * lichen[..., None]) + 0.5 * lichen[..., None] * np.array([0.80, 0.82, 0.62]))


def grass_png(size: int = 128) -> bytes:
    """Turf: blades as fine noise over broad patches of greener and drier grass."""
    rng = np.random.default_rng(1002)
    blades = tileable_noise(rng, size, beta=0.6)
    patches = tileable_noise(rng, size, beta=3.0)
    base = _mix((0.20, 0.36, 0.10), (0.42, 0.50, 0.20), patches)
    return png_bytes(base * (0.75 + 0.4 * blades[..., None]))


def _facade(wall: tuple[float, ...], frame: tuple[float, ...], glass: tuple[float, ...], window: tuple[float, float],
            seed: int, size: int = 64) -> bytes:
    """One bay of one storey: a wall with a framed window; ``window`` is its (width, height) fraction."""
    rng = np.random.default_rng(seed)
    y, x = (np.mgrid[0:size, 0:size] + 0.5) / size
    image = np.asarray(wall)[None, None, :] * (0.9 + 0.2 * tileable_noise(rng, size, beta=1.0))[..., None]
    half_w, half_h = window[0] / 2, window[1] / 2
    dx, dy = np.abs(x - 0.5), np.abs(y - 0.52)
    outer = (dx < half_w + 0.05) & (dy < half_h + 0.05)
    inner = (dx < half_w) & (dy < half_h)
    image[outer] = frame
    shine = np.clip(1.0 - (y - x + 0.5), 0.0, 1.0)[..., None]  # a diagonal sky reflection
    image[inner] = (_mix(glass, tuple(min(1.0, c + 0.35) for c in glass), shine[..., 0]))[inner]
    image[inner & (np.abs(x - 0.5) < 0.02)] = frame  # a mullion
    return png_bytes(image)


def brick_png() -> bytes:
    """Red-brick bay with a tall white-framed window."""
    return _facade((0.62, 0.30, 0.22), (0.92, 0.90, 0.85), (0.20, 0.30, 0.42), (0.42, 0.58), 1003)


def concrete_png() -> bytes:
    """Pale concrete bay with a wide ribbon window."""
    return _facade((0.80, 0.78, 0.74), (0.35, 0.36, 0.40), (0.25, 0.40, 0.55), (0.80, 0.45), 1004)


def sandstone_png() -> bytes:
    """Warm sandstone bay with an arched-looking tall window (library)."""
    return _facade((0.86, 0.74, 0.54), (0.55, 0.42, 0.30), (0.18, 0.26, 0.36), (0.36, 0.66), 1005)


TEXTURES: dict[str, Callable[[], bytes]] = {
    "stone.png": stone_png, "grass.png": grass_png, "facade_brick.png": brick_png,
    "facade_concrete.png": concrete_png, "facade_sandstone.png": sandstone_png,
}


def write_textures(directory: Path | str = TEXTURE_DIR) -> list[Path]:
    """Write every texture PNG into ``directory``; returns the paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, make in TEXTURES.items():
        write_bytes_atomic(directory / name, make())
        paths.append(directory / name)
    return paths
