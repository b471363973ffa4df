"""Golden-image checks shared by the effect tests: a per-pixel threshold and a failing-pixel fraction.

``assert_matches_golden(image, "phong_sphere")`` compares an (h, w, 3|4) uint8 frame with
``tests/gl/golden/phong_sphere.png``. A golden is written only when ``CAM2DANCE_UPDATE_GOLDEN=1`` (it is
created when missing, replaced when it differs beyond the tolerance); otherwise a missing golden fails
the test. On a mismatch the frame and a mask of the failing pixels go to a temporary folder that the
failure message names.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

GOLDEN_DIR = Path(__file__).resolve().parent / "golden"
UPDATE_ENV = "CAM2DANCE_UPDATE_GOLDEN"
_NAME = re.compile(r"^[a-z0-9_]+$")


def golden_path(name: str) -> Path:
    """The PNG file of golden ``name`` (lowercase letters, digits and '_')."""
    if not _NAME.match(name):
        raise ValueError(f"golden name {name!r} must be lowercase letters, digits and '_'")
    return GOLDEN_DIR / f"{name}.png"


def compare(image: np.ndarray, golden: np.ndarray, tol: int) -> tuple[float, int, np.ndarray]:
    """(fraction of pixels whose largest channel difference exceeds ``tol``, that largest difference, mask)."""
    diff = np.abs(image.astype(np.int16) - golden.astype(np.int16)).max(axis=2)
    failing = diff > tol
    return float(failing.mean()), int(diff.max(initial=0)), failing


def assert_matches_golden(image: np.ndarray, name: str, tol: int = 8, max_fail: float = 0.002) -> None:
    """Fail unless at most ``max_fail`` of the pixels differ from the golden by more than ``tol`` (0..255)."""
    image = np.ascontiguousarray(np.asarray(image)[..., :3], dtype=np.uint8)
    path = golden_path(name)
    if os.environ.get(UPDATE_ENV) == "1":
        if path.exists():
            old = _read(path)
            if old.shape == image.shape and compare(image, old, tol)[0] <= max_fail:
                return  # within tolerance: keep the old file, so goldens do not churn
        path.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(image, "RGB").save(path)
        return
    if not path.exists():
        raise AssertionError(f"golden {path} is missing; run with {UPDATE_ENV}=1 to create it, then look at it")
    golden = _read(path)
    if golden.shape != image.shape:
        raise AssertionError(f"golden {path}: size {golden.shape[1]}x{golden.shape[0]} but the frame is "
                             f"{image.shape[1]}x{image.shape[0]}")
    fraction, worst, failing = compare(image, golden, tol)
    if fraction > max_fail:
        out = Path(tempfile.mkdtemp(prefix=f"golden_{name}_"))
        Image.fromarray(image, "RGB").save(out / "actual.png")
        Image.fromarray((failing * 255).astype(np.uint8), "L").save(out / "failing.png")
        raise AssertionError(f"golden {path}: {fraction:.3%} of pixels differ by more than {tol} "
                             f"(allowed {max_fail:.3%}, worst {worst}); frame and mask in {out}")


def _read(path: Path) -> np.ndarray:
    with Image.open(path) as img:
        return np.asarray(img.convert("RGB"))
