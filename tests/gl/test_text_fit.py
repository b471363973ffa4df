"""Every drawn string fits: its box width (cut with an ellipsis), the GL texture limit, and any characters."""

from __future__ import annotations

import pygame
import pytest

from game.render.batch2d import Batch2D
from game.render.context import RenderContext
from game.render.text import ANCHORS, ELLIPSIS, MAX_CHARS, TextRenderer, drawable
from game.render.textures import TextureSizeError


@pytest.fixture(scope="module")
def batch(gl_window):
    batch = Batch2D(gl_window.ctx)
    yield batch
    batch.release()


def _texture_widths(text: TextRenderer) -> list[int]:
    return [texture.size[0] for texture in text._cache.values()]


def test_the_context_reads_the_texture_limit_once(ctx: RenderContext) -> None:
    assert isinstance(ctx.max_texture_size, int) and ctx.max_texture_size >= 1024


def test_a_texture_over_the_gl_limit_is_refused_and_leaves_nothing_alive(ctx: RenderContext) -> None:
    limit = ctx.max_texture_size
    live, created = len(ctx.live_objects()), ctx.stats()["texture"]["created"]
    for size in ((limit + 1, 1), (1, limit * 4), (100000, 1)):
        with pytest.raises(TextureSizeError, match=f"larger than .*{limit}"):
            ctx.texture2d(size, 4, label="huge")
    with pytest.raises(ValueError):  # data that does not fill the texture: released, not left alive
        ctx.texture2d((4, 4), 4, data=b"\0" * 3)
    assert len(ctx.live_objects()) == live and ctx.stats()["texture"]["created"] - created <= 1
    assert not ctx.errors()


def test_text_wider_than_the_gl_limit_draws_cut_to_the_limit(ctx: RenderContext, batch: Batch2D) -> None:
    """A 1,500-character title at a big size is ~50,000 px wide: it draws, cut, in one legal texture."""
    text = TextRenderer(ctx, batch)
    limit = ctx.max_texture_size
    long = "W" * 1500
    assert text._font(40).size(long)[0] > limit  # the case the issue saw
    x, y, w, h = text.draw(long, 0, 0, 40)
    assert 0 < w <= limit and max(_texture_widths(text)) <= limit
    assert text.fit(long, 40).endswith(ELLIPSIS)
    assert text.texture(long * 2, 40).size[0] <= limit  # the texture itself is never over the limit
    assert text.measure(long, 40) == (w, h)
    tiny = text.fit("i" * 5000, 1)  # small enough to fit, but cut before layout: the ellipsis says so
    assert tiny.endswith(ELLIPSIS) and len(tiny) <= MAX_CHARS + 1
    assert not ctx.errors()
    text.release()


def test_max_width_cuts_with_one_ellipsis(ctx: RenderContext, batch: Batch2D) -> None:
    text = TextRenderer(ctx, batch)
    title = "Tokimeki Memorial Extended Super Long Dance Remix " * 6
    rect = text.draw(title, 10, 10, 20, max_width=200)
    assert rect[2] <= 200 and rect[2] > 150  # as much as fits
    shown = text.fit(title, 20, 200)
    assert shown.endswith(ELLIPSIS) and shown.count(ELLIPSIS) == 1 and title.startswith(shown[:-1].rstrip())
    assert text.fit("short", 20, 200) == "short" and text.draw("short", 0, 0, 20, max_width=200)[2] < 200
    start = text.fit("/home/user/some/very/long/folder/name/song.ogg", 20, 150, cut="start")
    assert start.startswith(ELLIPSIS) and start.endswith("song.ogg") and text.measure(start, 20)[0] <= 150
    assert text.draw(title, 0, 0, 20, max_width=3)[2] <= 3  # not even the ellipsis fits: nothing is drawn
    assert text.measure(title, 20, max_width=200) == rect[2:]
    with pytest.raises(ValueError, match="cut"):
        text.fit(title, 20, 200, cut="middle")
    text.release()


def test_fitting_is_cached(ctx: RenderContext, batch: Batch2D, monkeypatch: pytest.MonkeyPatch) -> None:
    text = TextRenderer(ctx, batch)
    title = "x" * 3000
    text.draw(title, 0, 0, 24, max_width=300)
    calls = []
    font = text._font(24)
    monkeypatch.setattr(text, "_font", lambda size: calls.append(size) or font)
    for _ in range(5):
        text.draw(title, 0, 0, 24, max_width=300)
    assert len(calls) == 0, "a fitted string drawn again is neither measured nor searched again"
    text.release()


HOSTILE = [
    "Song \udc8a\udc9f name",  # a Shift-JIS folder name decoded with surrogateescape
    "\ud800", "\udfff" * 10, "\ud83d\ude00 surrogate pair",  # lone surrogates, an unpaired pair
    "nul\x00inside", "\x00", "tab\tnew\nline\rcr\x07bell\x1b[31m\x7f\x9b",  # control characters
    "\u202eRTL override\u202c", "עברית العربية", "😀🎵🕺🏽👨‍👩‍👧", "e\u0301\u0301\u0301" * 50,  # RTL, emoji, combining
    "\u200b", "\ufeff", "\u200d\u200c", "", " ", "\U0010ffff\ufffe\uffff",
]


@pytest.mark.parametrize("value", HOSTILE, ids=range(len(HOSTILE)))
def test_any_string_draws_without_error(ctx: RenderContext, batch: Batch2D, value: str) -> None:
    text = TextRenderer(ctx, batch)
    for anchor in ANCHORS:
        for width in (None, 0, 40, 1000):
            x, y, w, h = text.draw(value, 100, 50, 18, anchor=anchor, max_width=width)
            assert width is None or w <= width
    shown = text.fit(value, 18)
    assert shown == drawable(value) or shown.endswith(ELLIPSIS)
    shown.encode("utf-8")  # what reaches the font can be encoded: no surrogates
    assert "\x00" not in shown
    assert all(t.size[0] <= ctx.max_texture_size for t in text._cache.values())
    assert not ctx.errors()
    text.release()


def test_odd_box_widths_and_an_unrenderable_string(ctx: RenderContext, batch: Batch2D, caplog,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    text = TextRenderer(ctx, batch)
    for width in (float("nan"), float("inf"), -5.0, 1e300):
        assert 0 <= text.draw("Hello", 0, 0, 20, max_width=width)[2] <= ctx.max_texture_size
    assert text.draw("Hello", 0, 0, 20, max_width=-5.0)[2] == 0

    class Failing:  # a font that measures but cannot render (pygame raises on some strings)
        def __init__(self, font):
            self.font = font

        def size(self, value):
            return self.font.size(value)

        def render(self, *args):
            raise pygame.error("Text has zero width")

    failing = Failing(text._font(20))
    monkeypatch.setattr(text, "_font", lambda size: failing)
    with caplog.at_level("WARNING", logger="game.render.text"):
        for _ in range(3):
            assert text.draw("cannot", 5, 5, 20)[2] == 0
    assert len([r for r in caplog.records if "cannot be rendered" in r.getMessage()]) == 1
    with pytest.raises(RuntimeError, match="cannot be rendered"):
        text.texture("other", 20)
    text.release()
