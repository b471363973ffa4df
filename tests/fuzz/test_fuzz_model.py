"""Fuzz model files: damaged .obj text, .glb bytes and .gltf JSON load as finite meshes or raise ModelError."""

from __future__ import annotations

from pathlib import Path

from game.bench.fuzz import CASES, prepare, run_campaign
from game.scenes.model import load_model


def test_damaged_obj_files(tmp_path: Path) -> None:
    campaign = prepare("model_obj", tmp_path)
    assert load_model(campaign.path).meshes[0].texture is not None  # the base case is valid and textured
    result = run_campaign(campaign, CASES["model_obj"])
    assert result.cases >= CASES["model_obj"] and result.failures == 0, result.first_failure


def test_damaged_glb_files(tmp_path: Path) -> None:
    campaign = prepare("model_glb", tmp_path)
    assert len(load_model(campaign.path).meshes) == 2  # the base case is valid
    result = run_campaign(campaign, CASES["model_glb"])
    assert result.cases >= CASES["model_glb"] and result.failures == 0, result.first_failure


def test_damaged_gltf_files(tmp_path: Path) -> None:
    """A .gltf (JSON) with its buffer in a separate file: the JSON is what gets damaged."""
    campaign = prepare("model_gltf", tmp_path)
    assert len(load_model(campaign.path).meshes) == 1  # the base case is valid
    result = run_campaign(campaign, CASES["model_gltf"])
    assert result.cases >= CASES["model_gltf"] + 1 and result.failures == 0, result.first_failure
