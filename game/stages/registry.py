"""The stage registry: every ``*.toml`` in the stage folders, and the broken ones with their reason."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import NamedTuple

from game import paths
from game.stages.model import load_model
from game.stages.stage import StageDescriptor, StageError, load_stage

BUNDLED_STAGES = paths.BUNDLED_STAGES


class BrokenStage(NamedTuple):
    """A stage file that could not be used, and why."""

    path: Path
    reason: str


def scan_stages(dirs: Iterable[Path | str]) -> tuple[list[StageDescriptor], list[BrokenStage]]:
    """Parse every ``*.toml`` directly in each folder (sorted by name); a missing folder is broken too.

    A name used twice keeps the first stage found and reports the later file as broken; so is a stage file
    that is a symlink to a file outside its folder (its paths would resolve against a different root).
    """
    stages: list[StageDescriptor] = []
    broken: list[BrokenStage] = []
    seen: dict[str, Path] = {}
    for folder in map(Path, dirs):
        if not folder.is_dir():
            broken.append(BrokenStage(folder, "stage folder not found"))
            continue
        for file in sorted(folder.glob("*.toml")):
            problem = _link_problem(file, folder)
            if problem is not None:
                broken.append(BrokenStage(file, problem))
                continue
            try:
                stage = load_stage(file)
            except StageError as exc:
                broken.append(BrokenStage(file, _reason(exc, file)))
                continue
            if stage.name in seen:
                reason = f"stage name {stage.name!r} is already used by {seen[stage.name]}"
                broken.append(BrokenStage(file, reason))
                continue
            seen[stage.name] = file
            stages.append(stage)
    return stages, broken


def find_stage(name: str, dirs: Iterable[Path | str] | None = None) -> StageDescriptor:
    """The stage called ``name`` (default folder: the bundled stages); StageError lists the known ones."""
    dirs = [BUNDLED_STAGES] if dirs is None else list(dirs)
    stages, broken = scan_stages(dirs)
    for stage in stages:
        if stage.name == name:
            return stage
    for item in broken:
        if item.path.stem == name:
            raise StageError(f"{item.path}: {item.reason}")
    known = ", ".join(s.name for s in stages) or "none"
    raise StageError(f"{', '.join(map(str, dirs))}: no stage named {name!r} (known: {known})")


def stage_counts(stage: StageDescriptor) -> tuple[int, int]:
    """(vertices, triangles) of every model placement of ``stage``; loads the models (ModelError if bad)."""
    vertices = triangles = 0
    loaded = {}
    for ref in stage.models:
        if ref.path not in loaded:
            loaded[ref.path] = load_model(ref.path)
        vertices += loaded[ref.path].vertex_count
        triangles += loaded[ref.path].triangle_count
    return vertices, triangles


def _link_problem(file: Path, folder: Path) -> str | None:
    """Why a stage file that is a symlink cannot be used (it leads out of its folder, or loops), or None."""
    try:
        target = file.resolve()
    except (OSError, RuntimeError) as exc:  # a symlink loop
        return f"stage file cannot be resolved ({exc})"
    if target.parent != folder.resolve():
        return f"stage file is a link out of its folder (to {target})"
    return None


def _reason(exc: StageError, file: Path) -> str:
    """The problem part of a StageError (its message starts with the file, which BrokenStage has)."""
    text = str(exc)
    prefix = f"{file}: "
    return text[len(prefix):] if text.startswith(prefix) else text
