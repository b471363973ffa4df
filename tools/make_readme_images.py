"""Regenerate the README images: the simple stage in each effect and a strip comparing the shadow filters.

Run from the repository root: ``python tools/make_readme_images.py`` (headless: SDL offscreen + EGL).
Writes phong.png, toon.png, shadow.png (640x360) and shadow_filters.png into docs/images/.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
ROOT = Path(__file__).resolve().parents[1]
HERE = ROOT / "docs" / "images"
sys.path.insert(0, str(ROOT))

from PIL import Image, ImageDraw  # noqa: E402

from game.commands.stages import cmd_render  # noqa: E402
from game.render.effects.shadow import FILTERS  # noqa: E402

SIZE = (640, 360)
CROP = (30, 225, 210, 345)  # around the front-left pillar's shadow on the floor, in the 640x360 frame
ZOOM = 2
FILTER_MAP_SIZE = 512  # small enough that the filters' differences show at this zoom


def render(out: Path, effect: str, **overrides: object) -> None:
    """One frame of the simple stage through the ``render`` command."""
    args = argparse.Namespace(stage="simple", effect=effect, shadow_size=overrides.get("map_size"),
                              filter=overrides.get("filter"), size=SIZE, time=0.0, out=str(out), stages_dir=[])
    if cmd_render(args) != 0:
        raise SystemExit(f"rendering {out} failed")


def filter_strip(scratch: Path) -> Image.Image:
    """The same crop of the shadow effect with each filter, zoomed, labelled, side by side."""
    width, height = (CROP[2] - CROP[0]) * ZOOM, (CROP[3] - CROP[1]) * ZOOM
    strip = Image.new("RGB", (width * len(FILTERS), height + 22), (20, 20, 24))
    draw = ImageDraw.Draw(strip)
    for k, name in enumerate(FILTERS):
        path = scratch / f"filter_{name}.png"
        render(path, "shadow", filter=name, map_size=FILTER_MAP_SIZE)
        with Image.open(path) as frame:
            tile = frame.convert("RGB").crop(CROP).resize((width, height), Image.Resampling.NEAREST)
        strip.paste(tile, (k * width, 22))
        draw.text((k * width + 8, 5), f"{name} ({FILTER_MAP_SIZE}px map)", fill=(235, 235, 235))
    return strip


def main() -> None:
    """Write every image (atomically: temporary name, then rename)."""
    for effect in ("phong", "toon", "shadow"):
        target = HERE / f"{effect}.png"
        temporary = target.with_name(f".{effect}.tmp.png")
        render(temporary, effect)
        temporary.replace(target)
    with tempfile.TemporaryDirectory() as scratch:
        strip = filter_strip(Path(scratch))
    temporary = HERE / ".shadow_filters.tmp.png"
    strip.save(temporary)
    temporary.replace(HERE / "shadow_filters.png")


if __name__ == "__main__":
    main()
