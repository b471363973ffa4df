"""TextRenderer: single-line text rasterised by pygame.font, cached as textures, drawn by Batch2D.

Each (string, size, rgb) is rendered once into a texture and kept in an LRU cache; textures pushed out of
the cache are released. Colour alpha is applied as a tint when drawing, so fading text reuses its texture.
"""

from __future__ import annotations

import logging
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
TextKey = tuple[str, int, tuple[int, int, int]]


SYSTEM_FONTS = "dejavusans,liberationsans,freesans,arial,helvetica"  # tried when pygame's own font fails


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

    def measure(self, text: str, size: int) -> tuple[int, int]:
        """The (width, height) in pixels that ``text`` occupies at ``size`` (0 wide without a font)."""
        font = self._font(int(size))
        return font.size(text) if font is not None else (0, int(size))

    @staticmethod
    def _key(text: str, size: int, color: Sequence[float]) -> tuple[str, int, tuple[int, ...]]:
        return text, int(size), tuple(int(round(255 * min(max(float(c), 0.0), 1.0))) for c in color[:3])

    def _cached(self, key: tuple[str, int, tuple[int, ...]]) -> Texture | None:
        texture = self._cache.get(key)
        if texture is not None:
            self._cache.move_to_end(key)
        return texture

    def texture(self, text: str, size: int, color: Sequence[float] = (1.0, 1.0, 1.0)) -> Texture:
        """The cached texture of ``text`` (rendered on a miss; the least recently used entry is evicted)."""
        key = self._key(text, size, color)
        texture = self._cached(key)
        if texture is not None:
            return texture
        font = self._font(int(size))
        if font is None:
            raise RuntimeError("no font is available to render text")
        surface = font.render(text, True, key[2])
        width, height = surface.get_size()
        pixels = np.frombuffer(pygame.image.tobytes(surface, "RGBA"), dtype=np.uint8)
        pixels = pixels.reshape(height, width, 4)
        texture = self.ctx.texture2d((width, height), 4, data=pixels, label=f"text:{text[:24]}")
        self._cache[key] = texture
        while len(self._cache) > self.max_entries:
            _, evicted = self._cache.popitem(last=False)
            evicted.release()
        return texture

    def draw(self, text: str, x: float, y: float, size: int = 24,
             color: Sequence[float] = (1.0, 1.0, 1.0, 1.0),
             anchor: str = "topleft") -> tuple[int, int, int, int]:
        """Draw ``text`` with its ``anchor`` point (pygame.Rect names) at (x, y); returns the pixel rect."""
        if anchor not in ANCHORS:
            raise ValueError(f"text anchor must be one of {ANCHORS}, got {anchor!r}")
        # a cached texture knows its size: measuring would lay the text out again every frame
        texture = self._cached(self._key(text, size, color))
        if texture is not None:
            width, height = texture.size
        else:
            width, height = self.measure(text, size)
            if text and width > 0:  # zero-width text (e.g. only joiners) has nothing to render
                texture = self.texture(text, size, color)
        rect = pygame.Rect(0, 0, width, height)
        setattr(rect, anchor, (round(x), round(y)))  # whole pixels keep glyphs crisp
        if texture is not None and width > 0:
            alpha = float(color[3]) if len(color) > 3 else 1.0
            self.batch.draw_textured(texture, (rect.x, rect.y, rect.w, rect.h), color=(1.0, 1.0, 1.0, alpha))
        return (rect.x, rect.y, rect.w, rect.h)

    def __len__(self) -> int:
        return len(self._cache)

    def release(self) -> None:
        """Release every cached texture (and the batch if this renderer made it)."""
        for texture in self._cache.values():
            texture.release()
        self._cache.clear()
        if self._owns_batch:
            self.batch.release()
