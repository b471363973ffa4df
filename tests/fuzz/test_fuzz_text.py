"""Fuzz drawn text: hypothesis strings through the real TextRenderer on the offscreen GL context, at every
anchor, box width and two sizes: no exception, no GL error, textures within the GL limit, rects in the box."""

from __future__ import annotations

from pathlib import Path

import pytest

from game.bench.fuzz import CASES, prepare, run_campaign


def test_hostile_strings_draw_inside_their_box(ctx, tmp_path: Path) -> None:
    campaign = prepare("text", tmp_path, ctx)
    result = run_campaign(campaign, CASES["text"])
    assert result.cases >= CASES["text"] + len(campaign.examples) and result.failures == 0, result.first_failure


def test_a_renderer_that_overflows_its_box_is_caught(ctx, tmp_path: Path, monkeypatch) -> None:
    """The check is real: with the cut to the box width turned off, the campaign counts failures."""
    from game.render.text import TextRenderer

    fit = TextRenderer.fit
    monkeypatch.setattr(TextRenderer, "fit", lambda self, text, size, max_width=None, cut="end":
                        fit(self, text, size, None, cut))
    with pytest.raises(RuntimeError, match="outside the box"):  # even the base string overflows a box
        run_campaign(prepare("text", tmp_path, ctx), 5)
