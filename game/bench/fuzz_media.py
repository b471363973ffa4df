"""Fuzz targets for what the game shows: drawn text and texture images (used by ``game.bench.fuzz``).

``text``: hypothesis strings (very long, lone surrogates, control characters, NUL, RTL, emoji, combining
marks) drawn through the real TextRenderer on a GL context at every anchor, box width and two sizes. A case
passes when it draws without an exception or a GL error, every texture is within the GL limit and every
drawn rect within its box. ``image``: PNG, GIF and BMP files whose headers claim sizes around and far past
the limits of ``game.image_limits`` (and damaged copies of a valid PNG), as the texture of a model and as a
toon ramp. A case passes when the loader gives a texture within the limits or one error naming the file,
quickly (from the header, not by decoding).
"""

from __future__ import annotations

import io
import struct
import time
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from game.bench.fuzz_core import Campaign
    from game.render.context import RenderContext

WIDTHS = (None, 0, 1, 37, 240)  # box widths in pixels (None: only the GL limit)
SIZES = (9, 30)
SPECIAL = ("\ud800", "\udbff", "\udc8a", "\udfff", "\x00", "\x07", "\t", "\n", "\r", "\x1b", "\x7f", "\x85",
           "\x9b", "\u2028", "\u202e", "\u202d", "\u200f", "\u061c", "\u2067", "\u200b", "\u200d", "\ufeff",
           "\ufffd", "\ufffe", "\uffff", "\U0010ffff", "\U000e0001", "😀", "👨‍👩‍👧", "🏽", "\u0301", "\u0489",
           "\u20dd", "\ufdfa", "עברית", "العربية", "ソング", "𝕏", " ", "W", "…")
SLOW_IMAGE_S = 3.0  # a refused or loaded test image taking longer than this was decoded, not checked


def hostile_text() -> Any:
    """A hypothesis strategy of strings mixing every code point (surrogates too) with the special ones,
    now and then thousands of characters long; as UTF-8 bytes with surrogates passed through."""
    from hypothesis import strategies as st

    pieces = st.sampled_from(SPECIAL) | st.characters(exclude_categories=()) | st.text(max_size=8)
    mixed = st.lists(pieces, max_size=40).map("".join)
    long = st.tuples(mixed, st.integers(10, 3000)).map(lambda pair: (pair[0] or "W") * pair[1])
    return st.one_of(mixed, mixed, long).map(lambda s: s.encode("utf-8", "surrogatepass"))


def _box(anchor: str, x: int, width: int) -> tuple[int, int]:
    """The horizontal span a box of ``width`` has when its ``anchor`` point is at ``x``."""
    if anchor.endswith("left"):
        return x, x + width
    if anchor.endswith("right"):
        return x - width, x
    return x - width // 2 - 1, x + width // 2 + 1  # centred on a whole pixel: half a pixel either way


def text_campaign(tmp: Path, ctx: RenderContext) -> Campaign:
    """Strings drawn through a TextRenderer (a small cache: evictions are exercised too)."""
    from game.bench.fuzz_core import Campaign
    from game.render.batch2d import Batch2D
    from game.render.text import ANCHORS, TextRenderer

    batch = Batch2D(ctx)
    text = TextRenderer(ctx, batch, max_entries=16)
    limit = ctx.max_texture_size

    def check(path: Path) -> str | None:
        value = path.read_bytes().decode("utf-8", "surrogatepass")
        for size in SIZES:
            for width in WIDTHS:
                box = limit if width is None else width
                for anchor in ANCHORS:
                    x, y, w, h = text.draw(value, 400, 300, size, (1.0, 1.0, 1.0, 1.0), anchor, max_width=width)
                    left, right = _box(anchor, 400, box)
                    if w > 0 and not (left <= x and x + w <= right):
                        return f"rect {x}..{x + w} outside the box {left}..{right} ({anchor}, width {width})"
                    if h > limit:
                        return f"rect {h} px high, over the GL limit {limit}"
        over = [t.size for t in text._cache.values() if max(t.size) > limit]
        if over:
            return f"texture {over[0]} over the GL limit {limit}"
        errors = ctx.errors()
        return f"GL errors {[hex(e) for e in errors]}" if errors else None

    def cleanup() -> None:
        text.release()
        batch.release()

    examples = tuple(s.encode("utf-8", "surrogatepass") for s in (
        "W" * 1500, "\udc8a\udc9f" * 700, "\x00", "a\x00b", "\u200b", "\u202e" + "W" * 3000, "😀" * 2000,
        "e" + "\u0301" * 3000, "\ud83d\ude00", ""))
    return Campaign("text", tmp / "text.txt", b"Hello DDR", check, examples=examples, strategy=hostile_text,
                    cleanup=cleanup)


def image_header(kind: str, width: int, height: int) -> bytes:
    """A file of format ``kind`` ("png", "gif", "bmp") whose header claims ``width`` x ``height`` and
    whose pixel data is cut short: only a loader that decodes before checking the size gets far."""
    if kind == "png":
        ihdr = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
        chunk = struct.pack(">I", 13) + b"IHDR" + ihdr + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))
        idat = zlib.compress(b"\0" * 64)
        return (b"\x89PNG\r\n\x1a\n" + chunk + struct.pack(">I", len(idat)) + b"IDAT" + idat
                + struct.pack(">I", zlib.crc32(b"IDAT" + idat)))
    if kind == "gif":
        return b"GIF89a" + struct.pack("<HHBBB", width & 0xFFFF, height & 0xFFFF, 0, 0, 0) + b",\0\0\0\0" + b"\0" * 8
    info = struct.pack("<IiiHHIIiiII", 40, width, height, 1, 24, 0, 0, 2835, 2835, 0, 0)
    return b"BM" + struct.pack("<IHHI", 54 + 64, 0, 0, 54) + info + b"\0" * 64


def oversized_images(base: bytes) -> Any:
    """A hypothesis strategy: image headers with sides near and far past the limits, or damaged PNGs."""
    from hypothesis import strategies as st

    from game.bench.fuzz_core import damaged
    from game.image_limits import MAX_PIXELS, MAX_SIDE

    edges = (1, 2, 4095, 4096, 8191, 8192, MAX_SIDE - 1, MAX_SIDE, MAX_SIDE + 1, 65535, 100000, 2 ** 31 - 1)
    sides = st.sampled_from(edges) | st.integers(1, 2 ** 31 - 1) | st.integers(1, 3 * MAX_SIDE)
    budget = st.integers(1, MAX_SIDE).flatmap(  # just under and just over the decoded-pixel budget
        lambda w: st.tuples(st.just(w), st.sampled_from((MAX_PIXELS // w, MAX_PIXELS // w + 1))))
    sizes = st.tuples(sides, sides) | budget
    headers = st.tuples(st.sampled_from(("png", "gif", "bmp")), sizes).map(lambda k: image_header(k[0], *k[1]))
    return st.one_of(headers, headers, damaged(base, 3))


def image_campaign(tmp: Path) -> Campaign:
    """The fuzzed file is a model's texture (OBJ + MTL) and, in the same case, a toon ramp."""
    from PIL import Image

    from game.bench.fuzz_core import Campaign, names_file
    from game.image_limits import size_problem
    from game.render.ramps import RampError, load_ramp
    from game.stages.model import ModelError, load_model

    model = tmp / "tri.obj"
    model.write_text("mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl skin\n"
                     "f 1/1 2/2 3/3\n")
    (tmp / "tri.mtl").write_text("newmtl skin\nKd 1 1 1\nmap_Kd skin.png\n")

    def check(path: Path) -> str | None:
        start = time.perf_counter()
        try:
            texture = load_model(model).meshes[0].texture
        except ModelError as exc:
            problem = names_file(exc, model)
        else:
            shape = (0, 0) if texture is None else texture.shape
            problem = size_problem(shape[1], shape[0]) and f"a texture of {shape} was loaded"
        if problem is None:
            try:
                ramp = load_ramp(path)
            except RampError as exc:
                problem = names_file(exc, path)
            else:
                problem = size_problem(len(ramp), 1) and f"a ramp of {len(ramp)} texels was loaded"
        seconds = time.perf_counter() - start
        return problem or (f"slow: {seconds:.1f} s (decoded before checking)" if seconds > SLOW_IMAGE_S else None)

    def png(size: tuple[int, int], mode: str = "RGB") -> bytes:
        buffer = io.BytesIO()
        Image.new(mode, size).save(buffer, format="PNG")
        return buffer.getvalue()

    examples = (png((100000, 1)), png((1, 20000)), png((12000, 12000), "1"), png((16384, 1)), png((16385, 1)),
                image_header("png", 2 ** 31 - 1, 2 ** 31 - 1), image_header("gif", 65535, 65535),
                image_header("bmp", 100000, -100000),
                png((4, 4))[:41] + b"x\x9cc" + b"[" * 500)  # a broken chunk: PIL raises SyntaxError (found here)
    return Campaign("image", tmp / "skin.png", png((4, 4)), check, examples=examples,
                    strategy=lambda: oversized_images(png((4, 4))))


GL_SETUPS: dict[str, Callable[[Path, RenderContext], Campaign]] = {"text": text_campaign}
