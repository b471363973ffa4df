"""Fuzz model files: damaged .obj text, .glb bytes and .gltf JSON load as meshes finite as the float32 they are
uploaded as, or raise one short ModelError line naming the file."""

from __future__ import annotations

from pathlib import Path

from game.bench.fuzz import CASES, prepare, run_campaign
from game.stages.model import load_model


def test_damaged_obj_files(tmp_path: Path) -> None:
    campaign = prepare("model_obj", tmp_path)
    assert load_model(campaign.path).meshes[0].texture is not None  # the base case is valid and textured
    assert len(campaign.examples) == 8  # 1e39, 309- and 400-digit coordinates, nan, huge face indices
    result = run_campaign(campaign, CASES["model_obj"])
    assert result.cases >= CASES["model_obj"] + len(campaign.examples) and result.failures == 0, result.first_failure


def test_damaged_glb_files(tmp_path: Path) -> None:
    campaign = prepare("model_glb", tmp_path)
    assert len(load_model(campaign.path).meshes) == 2  # the base case is valid
    result = run_campaign(campaign, CASES["model_glb"])
    assert result.cases >= CASES["model_glb"] and result.failures == 0, result.first_failure


def test_damaged_gltf_files(tmp_path: Path) -> None:
    """A .gltf (JSON) with its buffer in a separate file: the JSON is what gets damaged."""
    campaign = prepare("model_gltf", tmp_path)
    assert len(load_model(campaign.path).meshes) == 1  # the base case is valid
    assert len(campaign.examples) == 6  # deep nesting; node matrices of 1e39, -3.5e38, a 400-digit int, NaN, 1e309
    result = run_campaign(campaign, CASES["model_gltf"])
    assert result.cases >= CASES["model_gltf"] + len(campaign.examples) and result.failures == 0, result.first_failure
