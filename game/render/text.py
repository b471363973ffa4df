"""TextRenderer: single-line text rasterised by pygame.font, cached as textures, drawn by Batch2D.

Each (string, size, rgb) is rendered once into a texture and kept in an LRU cache; textures pushed out of
the cache are released. Colour alpha is applied as a tint when drawing, so fading text reuses its texture.

Any string can be drawn: ``drawable`` replaces what no font can render (lone surrogates, control characters)
and ``fit`` cuts a string with an ellipsis to its box width, and always to the GL texture limit. This is the
one rule for text that is too long: screens give ``max_width``; nothing else measures to cut.
"""

from __future__ import annotations

import logging
import re
from collections import OrderedDict
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pygame

from game.render.batch2d import Batch2D

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.textures import Texture

log = logging.getLogger(__name__)

ANCHORS = ("topleft", "midtop", "topright", "midleft", "center", "midright", "bottomleft", "midbottom",
           "bottomright")
CUTS = ("end", "start")  # which end of a string too long for its box gives way to the ellipsis
ELLIPSIS = "\u2026"
MAX_CHARS = 1024  # longer strings are cut before layout: no box on any screen holds more
TextKey = tuple[str, int, tuple[int, int, int]]
FitKey = tuple[str, int, int, str]

SYSTEM_FONTS = "dejavusans,liberationsans,freesans,arial,helvetica"  # tried when pygame's own font fails
_SPACES = re.compile("[\t\n\r\v\f\x1c-\x1f\x85\u2028\u2029]")  # line and field breaks: one space each
_CONTROLS = re.compile("[\x00-\x1f\x7f-\x9f]")  # other control characters: shown as the replacement mark
_MARKS = "\u0300-\u036f\u0483-\u0489\u1ab0-\u1aff\u1dc0-\u1dff\u20d0-\u20ff\ufe20-\ufe2f"  # combining marks
_MARK_RUNS = re.compile(f"([{_MARKS}]{{{4}}})[{_MARKS}]+")  # more than 4 on one letter ("zalgo"): cut to 4


def drawable(text: str) -> str:
    """``text`` as a font can render it: surrogates joined or replaced by U+FFFD (a Shift-JIS name decoded
    with surrogateescape), line breaks as spaces, NUL and other control characters as U+FFFD, runs of more
    than 4 combining marks cut to 4 (they stack out of the line, and each costs the font ~25 us to lay out)."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:  # surrogates: pairs become their character, lone ones U+FFFD
        text = text.encode("utf-16-le", "surrogatepass").decode("utf-16-le", "replace")
    return _MARK_RUNS.sub(r"\1", _CONTROLS.sub("\ufffd", _SPACES.sub(" ", text)))


class TextRenderer:
    """Draws text at pixel positions; ``size`` is the font height in pixels, colours are 0..1 rgba."""

    def __init__(self, ctx: RenderContext, batch: Batch2D | None = None, font_path: Path | str | None = None,
                 max_entries: int = 128):
        if max_entries < 1:
            raise ValueError(f"TextRenderer max_entries must be at least 1, got {max_entries}")
        if not pygame.font.get_init():
            pygame.font.init()
        self.ctx = ctx
        self._owns_batch = batch is None
        self.batch = batch if batch is not None else Batch2D(ctx)
        self.max_entries = max_entries
        self.font_path = self._usable_font(font_path)
        self._fonts: dict[int, pygame.font.Font | None] = {}
        self._fallback: str | None = None  # a system font used when the default one cannot be loaded
        self._no_font = False  # no font at all: text is measured as empty and not drawn
        self._cache: OrderedDict[TextKey, Texture] = OrderedDict()
        self._fitted: OrderedDict[FitKey, str] = OrderedDict()  # (text, size, width, cut) -> what is drawn

    @staticmethod
    def _usable_font(font_path: Path | str | None) -> Path | None:
        """``font_path`` if pygame can load it; otherwise one warning and None (pygame's default font)."""
        if font_path is None:
            return None
        try:
            pygame.font.Font(str(font_path), 12)
        except (OSError, pygame.error) as exc:
            log.warning("font %s cannot be loaded (%s); using pygame's default font", font_path, exc)
            return None
        return Path(font_path)

    def _font(self, size: int) -> pygame.font.Font | None:
        """The font at ``size``: the chosen one, else a system font, else None (one warning, no text)."""
        if size in self._fonts:
            return self._fonts[size]
        font = None
        if not self._no_font:
            try:
                font = pygame.font.Font(self._fallback or (None if self.font_path is None else str(self.font_path)),
                                        size)
            except (OSError, pygame.error) as exc:
                font = self._system_font(size, exc)
        self._fonts[size] = font
        return font

    def _system_font(self, size: int, problem: Exception) -> pygame.font.Font | None:
        """After the default font failed: the first common system font that loads, else None for good."""
        path = pygame.font.match_font(SYSTEM_FONTS)
        if path:
            try:
                font = pygame.font.Font(path, size)
            except (OSError, pygame.error):
                pass
            else:
                self._fallback = path
                log.warning("the font cannot be loaded (%s); using %s", problem, path)
                return font
        self._no_font = True
        log.warning("no font could be loaded (%s); text is not drawn", problem)
        return None

    def _size(self, size: float) -> int:
        """``size`` in whole pixels, at least 1 and small enough that a line stays under the GL limit."""
        return max(1, min(int(size), self.ctx.max_texture_size // 4))

    def fit(self, text: str, size: int, max_width: float | None = None, cut: str = "end") -> str:
        """``text`` made drawable and, when wider than ``max_width`` pixels (and always the GL texture
        limit), cut by binary search to the longest part that fits with an ellipsis ("" if none does).

        ``cut="end"`` keeps the start (titles), ``"start"`` keeps the end (a file path). Results are cached.
        """
        key = self._fit_key(text, size, max_width, cut)
        fitted = self._fitted.get(key)
        if fitted is None:
            fitted = self._fit(*key)
            self._fitted[key] = fitted
            while len(self._fitted) > 4 * self.max_entries:
                self._fitted.popitem(last=False)
        else:
            self._fitted.move_to_end(key)
        return fitted

    def _fit_key(self, text: str, size: int, max_width: float | None, cut: str) -> FitKey:
        if cut not in CUTS:
            raise ValueError(f"text cut must be one of {CUTS}, got {cut!r}")
        limit = self.ctx.max_texture_size
        width = limit if max_width is None or not max_width < limit else max(0, int(max_width))  # nan: limit
        return text, self._size(size), width, cut

    def _fit(self, text: str, size: int, width: int, cut: str) -> str:
        cut_short = len(text) > MAX_CHARS  # then an ellipsis says so, even if the rest would fit
        text = drawable(text[:MAX_CHARS] if cut == "end" else text[-MAX_CHARS:])
        font = self._font(size)
        if font is None or (not cut_short and font.size(text)[0] <= width):
            return text

        def part(n: int) -> str:  # the string with n characters kept
            return text[:n].rstrip() + ELLIPSIS if cut == "end" else ELLIPSIS + text[len(text) - n:].lstrip()

        def fits(n: int) -> bool:
            return font.size(part(n))[0] <= width

        if not fits(0):
            return ""  # not even the ellipsis fits
        # the most characters kept that fit: doubling from 1 (a narrow box measures short strings only),
        # then halving between the last that fitted and the first that did not
        most = len(text) if cut_short else len(text) - 1  # the most that may fit: the whole uncut text does not
        lo, probe = 0, 1
        while probe <= most and fits(probe):
            lo, probe = probe, probe * 2
        hi = min(probe - 1, most)
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if fits(mid):
                lo = mid
            else:
                hi = mid - 1
        return part(lo)

    def measure(self, text: str, size: int, max_width: float | None = None, cut: str = "end") -> tuple[int, int]:
        """The (width, height) in pixels that ``text`` occupies at ``size`` once fitted (see ``fit``)."""
        shown = self.fit(text, size, max_width, cut)
        font = self._font(self._size(size))
        return font.size(shown) if font is not None else (0, self._size(size))

    def _key(self, text: str, size: int, color: Sequence[float]) -> tuple[str, int, tuple[int, ...]]:
        return text, self._size(size), tuple(int(round(255 * min(max(float(c), 0.0), 1.0))) for c in color[:3])

    def _cached(self, key: tuple[str, int, tuple[int, ...]]) -> Texture | None:
        texture = self._cache.get(key)
        if texture is not None:
            self._cache.move_to_end(key)
        return texture

    def texture(self, text: str, size: int, color: Sequence[float] = (1.0, 1.0, 1.0)) -> Texture:
        """The cached texture of ``text`` fitted to the GL limit (rendered on a miss; the least recently used
        entry is evicted). Raises RuntimeError when there is no font or nothing of ``text`` can be shown."""
        return self._texture(self.fit(text, size), size, color)

    def _texture(self, shown: str, size: int, color: Sequence[float]) -> Texture:
        key = self._key(shown, size, color)
        texture = self._cached(key)
        if texture is not None:
            return texture
        font = self._font(key[1])
        if font is None:
            raise RuntimeError("no font is available to render text")
        try:
            surface = font.render(shown, True, key[2])
        except (pygame.error, ValueError, UnicodeError) as exc:  # e.g. "Text has zero width"
            raise RuntimeError(f"text {shown[:40]!r} cannot be rendered: {exc}") from exc
        width, height = surface.get_size()
        pixels = np.frombuffer(pygame.image.tobytes(surface, "RGBA"), dtype=np.uint8)
        limit = self.ctx.max_texture_size  # fit measured it under the limit; a glyph's overhang may not be
        pixels = pixels.reshape(height, width, 4)[:limit, :limit]
        texture = self.ctx.texture2d((pixels.shape[1], pixels.shape[0]), 4, data=np.ascontiguousarray(pixels),
                                     label=f"text:{shown[:24]}")
        self._cache[key] = texture
        while len(self._cache) > self.max_entries:
            _, evicted = self._cache.popitem(last=False)
            evicted.release()
        return texture

    def draw(self, text: str, x: float, y: float, size: int = 24,
             color: Sequence[float] = (1.0, 1.0, 1.0, 1.0),
             anchor: str = "topleft", max_width: float | None = None, cut: str = "end",
             outline: float = 0.0) -> tuple[int, int, int, int]:
        """Draw ``text`` with its ``anchor`` point (pygame.Rect names) at (x, y), cut to ``max_width`` pixels
        (see ``fit``); returns the pixel rect. ``outline`` > 0 rings it with that many pixels of black (read on
        any background)."""
        if anchor not in ANCHORS:
            raise ValueError(f"text anchor must be one of {ANCHORS}, got {anchor!r}")
        shown = self.fit(text, size, max_width, cut)
        # a cached texture knows its size: measuring would lay the text out again every frame
        texture = self._cached(self._key(shown, size, color))
        if texture is not None:
            width, height = texture.size
        else:
            font = self._font(self._size(size))
            width, height = font.size(shown) if font is not None else (0, self._size(size))
            if shown and width > 0:  # zero-width text (e.g. only joiners) has nothing to render
                try:
                    texture = self._texture(shown, size, color)
                except RuntimeError as exc:  # the font cannot render it after all: the box stays empty
                    log.warning("%s", exc)
                    self._fitted[self._fit_key(text, size, max_width, cut)] = ""  # said once, not every frame
                    width = 0
                else:
                    width, height = texture.size
        rect = pygame.Rect(0, 0, width, height)
        setattr(rect, anchor, (round(x), round(y)))  # whole pixels keep glyphs crisp
        if texture is not None and width > 0:
            alpha = float(color[3]) if len(color) > 3 else 1.0
            if outline > 0:
                ink = self._texture(shown, size, (0.0, 0.0, 0.0))
                o = max(1, round(outline))
                for dx, dy in ((-o, 0), (o, 0), (0, -o), (0, o), (-o, -o), (o, o), (-o, o), (o, -o)):
                    self.batch.draw_textured(ink, (rect.x + dx, rect.y + dy, rect.w, rect.h),
                                             color=(1.0, 1.0, 1.0, alpha * 0.85))
            self.batch.draw_textured(texture, (rect.x, rect.y, rect.w, rect.h), color=(1.0, 1.0, 1.0, alpha))
        return (rect.x, rect.y, rect.w, rect.h)

    def __len__(self) -> int:
        return len(self._cache)

    def release(self) -> None:
        """Release every cached texture (and the batch if this renderer made it)."""
        for texture in self._cache.values():
            texture.release()
        self._cache.clear()
        self._fitted.clear()
        if self._owns_batch:
            self.batch.release()
