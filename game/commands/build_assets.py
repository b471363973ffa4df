"""The ``build-assets`` command: rebuild every generated model and texture, byte for byte, from its seed.

Writes into an asset root (default the bundled ``assets/``): ``models/*.glb``, ``textures/*.png`` and the
toon ramps in ``textures/ramps/``. ``--check`` builds into a temporary folder instead and compares with the
root, listing the files that differ (exit status 1), so a stale committed asset is caught.
"""

from __future__ import annotations

import argparse
import filecmp
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from game.cli_args import output_dir
from game.paths import ASSETS
from game.progress_text import BAR_WIDTH, bar_text

ASSET_ROOT = ASSETS
Task = tuple[str, Callable[[], list[Path]]]


def asset_tasks(root: Path) -> list[Task]:
    """(label, build) for every generated asset under ``root``; each build returns the paths it wrote."""
    # imported here, not at the top: the CLI imports this module for its parser, and the builders pull in
    # trimesh and PIL, which only a build needs
    from game.content.sync_song import write_calibration
    from game.render.ramps import write_presets
    from game.stages.builders.campus import write_campus
    from game.stages.builders.floor import write_simple_floor
    from game.stages.builders.showcase import write_showcase
    from game.stages.builders.stonehenge import write_stonehenge
    from game.stages.builders.textures import write_textures

    models, textures = root / "models", root / "textures"
    for folder in (models, textures / "ramps"):
        folder.mkdir(parents=True, exist_ok=True)
    return [
        ("textures", lambda: write_textures(textures)),
        ("toon ramps", lambda: write_presets(textures / "ramps")),
        ("simple floor", lambda: [write_simple_floor(models / "simple_floor.glb")]),
        ("stonehenge", lambda: [write_stonehenge(models / "stonehenge.glb")]),
        ("campus", lambda: write_campus(models)),
        ("showcase", lambda: [write_showcase(models / "showcase.glb")]),
        ("calibration song", lambda: write_calibration(root / "calibration")),
    ]


class ProgressBar:
    """A one-line text progress bar (``[#####-----] 3/6 label``), redrawn in place on ``stream``."""

    def __init__(self, total: int, stream: TextIO, width: int = BAR_WIDTH) -> None:
        self.total, self.stream, self.width, self.done = total, stream, width, 0

    def show(self, label: str) -> None:
        fraction = self.done / max(self.total, 1)
        self.stream.write(f"\r{bar_text(fraction, self.width)} {self.done}/{self.total} {label:<16}")
        self.stream.flush()

    def step(self, label: str) -> None:
        self.done += 1
        self.show(label)
        if self.done == self.total:
            self.stream.write("\n")


def build_all(root: Path, stream: TextIO = sys.stderr) -> list[Path]:
    """Run every task into ``root`` with a progress bar on ``stream``; returns every path written."""
    tasks = asset_tasks(root)
    bar = ProgressBar(len(tasks), stream)
    written = []
    for label, build in tasks:
        bar.show(label)
        written += build()
        bar.step(label)
    return written


def differing(built: list[Path], built_root: Path, root: Path) -> list[Path]:
    """The files of ``built`` (under ``built_root``) whose bytes differ from, or are missing in, ``root``."""
    out = []
    for path in built:
        committed = root / path.relative_to(built_root)
        if not committed.is_file() or not filecmp.cmp(path, committed, shallow=False):
            out.append(committed)
    return out


def cmd_build_assets(args: argparse.Namespace) -> int:
    """Rebuild the assets into ``args.root``, or with ``args.check`` compare a fresh build with it."""
    root = Path(args.root)
    if not args.check:
        written = build_all(root)
        print(f"{len(written)} files written under {root}")
        return 0
    with tempfile.TemporaryDirectory(prefix="cam2dance-assets-") as tmp:
        written = build_all(Path(tmp))
        stale = differing(written, Path(tmp), root)
    for path in stale:
        print(f"{path}: differs from a fresh build (run build-assets)")
    print(f"{len(written) - len(stale)} of {len(written)} files match a fresh build")
    return 1 if stale else 0


def add_build_assets_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``build-assets`` on a sub-command parser set; returns its parser."""
    p = subparsers.add_parser("build-assets", help="rebuild every generated model and texture from its seed")
    p.add_argument("--root", type=output_dir, default=ASSET_ROOT, help="asset root to write into (default: assets/)")
    p.add_argument("--check", action="store_true",
                   help="build into a temporary folder and list the files that differ from the root's")
    return p


COMMANDS = {"build-assets": "cmd_build_assets"}
ORDER = 60
register = add_build_assets_parser
