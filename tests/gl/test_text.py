"""TextRenderer: glyph pixels inside the returned box, anchors, an LRU cache that releases textures."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from game.render.batch2d import Batch2D
from game.render.context import RenderContext
from game.render.text import TextRenderer


@pytest.fixture(scope="module")
def batch(gl_window):
    batch = Batch2D(gl_window.ctx)
    yield batch
    batch.release()


def test_text_draws_inside_its_box_only(ctx: RenderContext, batch: Batch2D) -> None:
    text = TextRenderer(ctx, batch)
    ctx.screen.clear((0.0, 0.0, 0.0, 1.0))
    x, y, w, h = text.draw("Hello DDR", 20, 30, 24, (1.0, 1.0, 1.0, 1.0))
    image = ctx.screen.read_rgb()
    assert (x, y) == (20, 30) and (w, h) == text.measure("Hello DDR", 24) and w > 60 and h >= 15
    inside = image[y:y + h, x:x + w]
    assert (inside.max(axis=2) > 128).sum() > 0.1 * w * h  # glyphs present
    outside = image.copy()
    outside[y:y + h, x:x + w] = 0
    assert outside.max() == 0
    assert np.all(inside[..., 0] == inside[..., 2])  # white text stays grey-scale
    text.release()


def test_anchor_and_colour(ctx: RenderContext, batch: Batch2D) -> None:
    text = TextRenderer(ctx, batch)
    ctx.screen.clear((0.0, 0.0, 0.0, 1.0))
    x, y, w, h = text.draw("MISS", 128, 96, 32, (1.0, 0.0, 0.0, 1.0), anchor="center")
    assert abs((x + w / 2) - 128) <= 1 and abs((y + h / 2) - 96) <= 1
    lit = ctx.screen.read_rgb()[y:y + h, x:x + w]
    assert lit[..., 0].max() == 255 and lit[..., 1:].max() == 0
    with pytest.raises(ValueError, match="anchor"):
        text.draw("x", 0, 0, anchor="middle")
    assert text.draw("", 5, 5)[2] == 0  # empty strings draw nothing
    assert text.draw("\u200b", 5, 5)[2] == 0 and len(text) == 1  # zero-width text too (pygame cannot render it)
    first = text.draw("MISS", 128, 96, 32, (1.0, 0.0, 0.0, 1.0), anchor="center")
    assert first == (x, y, w, h)  # the box from the cached texture is the measured one
    text.release()


def test_cache_reuses_textures_and_alpha_is_a_tint(ctx: RenderContext, batch: Batch2D) -> None:
    text = TextRenderer(ctx, batch)
    created = ctx.stats()["texture"]["created"]
    for alpha in (1.0, 0.5, 0.25):
        text.draw("GREAT", 10, 10, 20, (0.2, 1.0, 0.2, alpha))
    assert len(text) == 1 and ctx.stats()["texture"]["created"] == created + 1
    text.draw("GREAT", 10, 10, 28, (0.2, 1.0, 0.2, 1.0))  # new size: new entry
    text.draw("GREAT", 10, 10, 20, (1.0, 1.0, 1.0, 1.0))  # new colour: new entry
    assert len(text) == 3
    text.release()
    assert len(text) == 0


def test_cache_eviction_releases_textures(ctx: RenderContext, batch: Batch2D) -> None:
    text = TextRenderer(ctx, batch, max_entries=2)
    released = ctx.stats()["texture"]["released"]
    first = text.texture("one", 16)
    second = text.texture("two", 16)
    assert text.texture("one", 16) is first  # a hit: "two" is now the least recently used
    text.texture("three", 16)
    assert len(text) == 2 and second.released and not first.released
    text.texture("four", 16)
    assert first.released and ctx.stats()["texture"]["released"] == released + 2
    text.release()
    assert ctx.stats()["texture"]["released"] == released + 4


def test_missing_font_warns_once_and_falls_back(ctx: RenderContext, batch: Batch2D, caplog, tmp_path) -> None:
    missing = tmp_path / "nope.ttf"
    with caplog.at_level(logging.WARNING, logger="game.render.text"):
        text = TextRenderer(ctx, batch, font_path=missing)
        text.draw("fallback", 0, 0, 18)
        text.draw("again", 0, 30, 18)
    warnings = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 1 and str(missing) in warnings[0].getMessage()
    assert text.font_path is None and len(text) == 2
    text.release()
