"""Song select's banner and background images: decoded off the main loop (a worker thread in a live game), scaled
down to what is drawn, uploaded as textures on the main thread, the last few kept.

An image is checked from its header first (``game.image_limits``: a side over the texture limit, or more
decoded pixels than the budget, is refused before a pixel is decoded); one that cannot be read is one line, said
once, and no image is drawn for it.
"""

from __future__ import annotations

import warnings
from collections import OrderedDict
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from game.image_limits import DECODE_ERRORS, header_problem
from game.messages import cut
from game.names import native_path, printable

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.textures import Texture

__all__ = ["ART_SIZES", "ArtError", "SongArt", "decode_art"]

ART_SIZES = {"banner": (1024, 512), "background": (1920, 1080)}  # the largest decoded: bigger ones are scaled
KEEP = 8  # textures kept (the songs around the highlight, as the player goes back and forth)


class ArtError(Exception):
    """An image that cannot be shown; the message names the file and the problem."""


def decode_art(path: Path, max_size: tuple[int, int], what: str = "image") -> np.ndarray:
    """The image at ``path`` as (h, w, 4) uint8 RGBA, top row first, scaled to fit ``max_size``; ArtError (one
    line) when it is too large or cannot be read."""
    from PIL import Image

    problem = header_problem(native_path(path))
    if problem is not None:
        raise ArtError(f"{printable(path)}: the {what} {problem}; not shown")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # PIL's warnings (bomb size, odd chunks): the checks above say it
            with Image.open(native_path(path)) as image:
                image.draft("RGB", max_size)  # a JPEG decodes straight at a fraction of its size
                image.load()
                rgba = image.convert("RGBA")
        if rgba.width > max_size[0] or rgba.height > max_size[1]:
            rgba.thumbnail(max_size, Image.Resampling.BILINEAR)
        return np.ascontiguousarray(np.asarray(rgba, dtype=np.uint8))
    except FileNotFoundError:
        raise ArtError(f"{printable(path)}: the {what} file is gone; not shown") from None
    except (*DECODE_ERRORS, Image.DecompressionBombError) as exc:
        raise ArtError(f"{printable(path)}: the {what} is not a readable image ({cut(str(exc), 100)}); "
                       "not shown") from None


class SongArt:
    """Textures of song images by (path, kind): ``texture`` hands what is ready and asks for the rest; ``poll``
    takes what the worker decoded (and the lines of images that failed); ``release`` frees them all."""

    def __init__(self, threaded: bool = True, keep: int = KEEP) -> None:
        self.keep = keep
        self.threaded = threaded
        self._pool: ThreadPoolExecutor | None = None  # made when first needed
        self._textures: OrderedDict[tuple[Path, str], Texture] = OrderedDict()
        self._decoding: dict[tuple[Path, str], Future[np.ndarray]] = {}
        self._ready: list[tuple[tuple[Path, str], np.ndarray]] = []
        self._failed: set[Path] = set()
        self._lines: list[str] = []

    def texture(self, ctx: RenderContext, path: Path | None, kind: str) -> Texture | None:
        """The texture of ``path`` as a ``kind`` ("banner" or "background") if it is ready, else None (asked
        for: it comes in a later frame, or at once when not threaded)."""
        if path is None or path in self._failed:
            return None
        key = (path, kind)
        texture = self._textures.get(key)
        if texture is not None:
            self._textures.move_to_end(key)
            return texture
        if key not in self._decoding:
            if not self.threaded:
                self._take(key, lambda: decode_art(path, ART_SIZES[kind], kind))
                self._upload(ctx)
                return self._textures.get(key)
            if self._pool is None:
                self._pool = ThreadPoolExecutor(1, thread_name_prefix="song-art")
            for other, future in list(self._decoding.items()):  # scrolling on: the songs passed are not decoded
                if other[1] == kind and future.cancel():
                    del self._decoding[other]
            self._decoding[key] = self._pool.submit(decode_art, path, ART_SIZES[kind], kind)
        return None

    def poll(self, ctx: RenderContext) -> list[str]:
        """Upload what the worker has decoded; the lines of the images that failed since the last call."""
        for key, future in list(self._decoding.items()):
            if future.done():
                del self._decoding[key]
                self._take(key, future.result)
        self._upload(ctx)
        lines, self._lines = self._lines, []
        return lines

    def _take(self, key: tuple[Path, str], result: object) -> None:
        try:
            self._ready.append((key, result()))  # type: ignore[operator]
        except ArtError as exc:
            self._failed.add(key[0])
            self._lines.append(str(exc))
        except Exception as exc:  # noqa: BLE001 - a decoder's own failure (out of memory, a bug): one line
            self._failed.add(key[0])
            self._lines.append(f"{printable(key[0])}: the {key[1]} cannot be shown ({cut(repr(exc), 100)})")

    def _upload(self, ctx: RenderContext) -> None:
        from game.render.textures import TextureSizeError

        for key, rgba in self._ready:
            try:
                texture = ctx.texture2d((rgba.shape[1], rgba.shape[0]), 4, "u1", rgba, label=f"song {key[1]}")
            except TextureSizeError as exc:
                self._failed.add(key[0])
                self._lines.append(f"{printable(key[0])}: {exc}; not shown")
                continue
            self._textures[key] = texture
            while len(self._textures) > self.keep:
                self._textures.popitem(last=False)[1].release()
        self._ready.clear()

    def release(self) -> None:
        """Free every texture and end the worker (what it is decoding is dropped)."""
        for texture in self._textures.values():
            texture.release()
        self._textures.clear()
        self._ready.clear()
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
        self._decoding.clear()
