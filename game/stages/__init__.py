"""Stages as data: model import, stage descriptors (TOML) and the stage registry. No GL here."""

from game.stages.model import FORMATS, MeshData, ModelData, ModelError, load_model
from game.stages.registry import BUNDLED_STAGES, BrokenStage, find_stage, scan_stages, stage_counts
from game.stages.stage import (
    EFFECT_NAMES,
    CameraDesc,
    CameraKey,
    CloudsDesc,
    DancerDesc,
    LightDesc,
    ModelRef,
    SkyDesc,
    StageDescriptor,
    StageError,
    load_stage,
    resolve_inside,
)

__all__ = [
    "BUNDLED_STAGES", "EFFECT_NAMES", "FORMATS", "BrokenStage", "CameraDesc", "CameraKey", "CloudsDesc", "DancerDesc",
    "LightDesc", "MeshData", "ModelData", "ModelError", "ModelRef", "SkyDesc", "StageDescriptor",
    "StageError", "find_stage", "load_model", "load_stage", "resolve_inside", "scan_stages", "stage_counts",
]
