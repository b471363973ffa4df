"""Fuzz oversized images: headers claiming sizes around and far past the image limits, and damaged PNGs, as a
model's texture and as a toon ramp: a texture within the limits or one error naming the file, quickly."""

from __future__ import annotations

from pathlib import Path

from game.bench.fuzz import CASES, prepare, run_campaign
from game.stages.model import load_model


def test_oversized_images_are_refused_from_their_headers(tmp_path: Path) -> None:
    campaign = prepare("image", tmp_path)
    assert load_model(tmp_path / "tri.obj").meshes[0].texture.shape == (4, 4, 4)  # the base case is valid
    result = run_campaign(campaign, CASES["image"])
    assert result.cases >= CASES["image"] + len(campaign.examples) and result.failures == 0, result.first_failure
    assert result.slowest_case_ms < 3000


def test_a_loader_without_the_limits_is_caught(tmp_path: Path, monkeypatch) -> None:
    """The check is real: with the header checks turned off, a 100000x1 texture loads and is counted."""
    import dataclasses

    import game.render.ramps
    import game.stages.model

    campaign = prepare("image", tmp_path)
    for module in (game.stages.model, game.render.ramps):
        monkeypatch.setattr(module, "header_problem", lambda source: None)
    monkeypatch.setattr(game.stages.model, "size_problem", lambda width, height: None)
    result = run_campaign(dataclasses.replace(campaign, examples=campaign.examples[:1]), 3)
    assert result.failures >= 1 and "was loaded" in result.first_failure, result.first_failure
