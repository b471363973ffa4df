"""Toon shading ramps: deterministic banded 1D ramps, their PNG files, and upload as 1D textures.

A ramp is a (W, 4) uint8 RGBA array. The toon shader samples it with NEAREST filtering and
CLAMP_TO_EDGE at a coordinate ``u`` in [0, 1], so the value used is texel ``min(floor(u * W), W - 1)``:
band boundaries always lie on texel edges ``k / W``. Only RGB is used (it tints the light); alpha is 255.

Generated bands: band ``i`` of ``levels`` covers the texels whose centre lies in ``[edges[i-1],
edges[i])``. Diffuse presets put their edges at ``(k / n) ** 1.5`` (more bands towards the dark side,
the usual cel look); specular presets at ``k / n``. Both step linearly from 0 (unlit) to 1.
Run ``python -m game.render.ramps [DIR]`` to regenerate the PNG assets (default assets/textures/ramps).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image

from game.image_limits import DECODE_ERRORS, header_problem
from game.paths import RAMPS

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.textures import Texture

DEFAULT_WIDTH = 256
MAX_WIDTH = 4096
MIN_BANDS, MAX_BANDS = 2, 5
ASSET_DIR = RAMPS


class RampError(ValueError):
    """A ramp file or array is unusable; the message names the file and the problem."""


def band_ramp(levels: Sequence[float], edges: Sequence[float] | None = None, width: int = DEFAULT_WIDTH,
              color: Sequence[float] = (1.0, 1.0, 1.0)) -> np.ndarray:
    """A (width, 4) uint8 ramp of ``len(levels)`` flat bands separated at ``edges`` (default: even)."""
    levels = np.asarray(levels, dtype=np.float64)
    if levels.ndim != 1 or levels.size < 1:
        raise RampError(f"ramp levels must be a non-empty list, got {levels.tolist()}")
    if not np.all((levels >= 0.0) & (levels <= 1.0)):
        raise RampError(f"ramp levels must lie in [0, 1], got {levels.tolist()}")
    if edges is None:
        edges = np.arange(1, levels.size) / levels.size
    edges = np.asarray(edges, dtype=np.float64)
    if edges.shape != (levels.size - 1,) or np.any(np.diff(edges) <= 0) or (
            edges.size and (edges[0] <= 0.0 or edges[-1] >= 1.0)):
        raise RampError(f"ramp edges must be {levels.size - 1} increasing values in (0, 1), got {edges.tolist()}")
    if not 1 <= width <= MAX_WIDTH:
        raise RampError(f"ramp width must be 1..{MAX_WIDTH}, got {width}")
    centres = (np.arange(width) + 0.5) / width
    band = np.searchsorted(edges, centres, side="right")
    rgb = levels[band][:, None] * np.clip(np.asarray(color, dtype=np.float64), 0.0, 1.0)[None, :3]
    ramp = np.full((width, 4), 255, dtype=np.uint8)
    ramp[:, :3] = np.round(rgb * 255.0).astype(np.uint8)
    return ramp


def _check_bands(bands: int) -> None:
    if not MIN_BANDS <= bands <= MAX_BANDS:
        raise RampError(f"a generated ramp has {MIN_BANDS} to {MAX_BANDS} bands, got {bands}")


def diffuse_ramp(bands: int, width: int = DEFAULT_WIDTH) -> np.ndarray:
    """The preset diffuse ramp with ``bands`` bands (edges at (k/n)^1.5, levels 0 .. 1)."""
    _check_bands(bands)
    edges = (np.arange(1, bands) / bands) ** 1.5
    return band_ramp(np.linspace(0.0, 1.0, bands), edges, width)


def specular_ramp(bands: int, width: int = DEFAULT_WIDTH) -> np.ndarray:
    """The preset specular ramp with ``bands`` bands (edges at k/n, levels 0 .. 1)."""
    _check_bands(bands)
    return band_ramp(np.linspace(0.0, 1.0, bands), None, width)


def flat_ramp(level: float = 0.0, width: int = DEFAULT_WIDTH) -> np.ndarray:
    """A one-band ramp, e.g. level 0 switches specular highlights off."""
    return band_ramp([level], None, width)


def preset_ramps(width: int = DEFAULT_WIDTH) -> dict[str, np.ndarray]:
    """Every shipped ramp by file name: diffuse 2-5 bands, specular 2-3 bands, specular off."""
    ramps = {f"diffuse_{n}band.png": diffuse_ramp(n, width) for n in range(MIN_BANDS, MAX_BANDS + 1)}
    ramps |= {f"specular_{n}band.png": specular_ramp(n, width) for n in (2, 3)}
    ramps["specular_off.png"] = flat_ramp(0.0, width)
    return ramps


def count_bands(ramp: np.ndarray) -> int:
    """How many runs of equal texels the ramp has."""
    arr = np.asarray(ramp)
    return 1 + int(np.count_nonzero(np.any(arr[1:] != arr[:-1], axis=1)))


def ramp_lookup(ramp: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The RGB (0..1) a NEAREST, CLAMP_TO_EDGE sampler returns at coordinates ``u``: texel floor(u * W)."""
    arr = np.asarray(ramp)
    index = np.clip(np.floor(np.asarray(u, dtype=np.float64) * arr.shape[0]), 0, arr.shape[0] - 1)
    return arr[index.astype(np.intp), :3].astype(np.float64) / 255.0


def save_ramp(path: Path | str, ramp: np.ndarray) -> None:
    """Write a ramp as a W x 1 RGBA PNG (written to a temporary file, then renamed)."""
    path = Path(path)
    arr = validate_ramp(ramp, str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".tmp")
    Image.fromarray(arr[None, :, :]).save(temporary, format="PNG")
    temporary.replace(path)


def load_ramp(source: Path | str | np.ndarray) -> np.ndarray:
    """A (W, 4) uint8 ramp from a PNG path (its top row is the ramp) or from an already loaded array."""
    if isinstance(source, np.ndarray):
        return validate_ramp(source, "ramp array")
    path = Path(source)
    problem = header_problem(path)  # before a pixel is decoded (None for a missing file: said below)
    if problem is not None:
        raise RampError(f"{path}: ramp image {problem}")
    try:
        with Image.open(path) as image:
            image.load()
            rgba = np.asarray(image.convert("RGBA"))
    except FileNotFoundError as exc:
        raise RampError(f"{path}: ramp file not found") from exc
    except DECODE_ERRORS as exc:  # UnidentifiedImageError is an OSError
        raise RampError(f"{path}: not a readable image: {exc}") from exc
    return validate_ramp(rgba[0], str(path))


def validate_ramp(ramp: np.ndarray, where: str) -> np.ndarray:
    """``ramp`` as a contiguous (W, 4) uint8 array; RampError naming ``where`` if it is not one."""
    arr = np.asarray(ramp)
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise RampError(f"{where}: a ramp must be an array of shape (W, 4), got {arr.shape}")
    if arr.dtype != np.uint8:
        raise RampError(f"{where}: a ramp must be uint8, got {arr.dtype}")
    if not 1 <= arr.shape[0] <= MAX_WIDTH:
        raise RampError(f"{where}: ramp width must be 1..{MAX_WIDTH}, got {arr.shape[0]}")
    return np.ascontiguousarray(arr)


def ramp_texture(ctx: RenderContext, ramp: np.ndarray, label: str = "ramp") -> Texture:
    """Upload a ramp as a 1D RGBA8 texture with NEAREST filtering and CLAMP_TO_EDGE."""
    arr = validate_ramp(ramp, label)
    return ctx.texture1d(arr.shape[0], 4, "u1", arr, filter="nearest", wrap="clamp", label=label)


def write_presets(directory: Path | str = ASSET_DIR) -> list[Path]:
    """(Re)write every preset ramp PNG into ``directory``; returns the paths written."""
    written = []
    for name, ramp in preset_ramps().items():
        save_ramp(Path(directory) / name, ramp)
        written.append(Path(directory) / name)
    return written


if __name__ == "__main__":
    from game.cli_args import folder_argument

    for written_path in write_presets(folder_argument("python -m game.render.ramps", Path(ASSET_DIR))):
        print(written_path)
