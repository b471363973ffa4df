"""Batch2D: many anti-aliased 2D shapes (arrows, receptors, mines, holds, rects, circles) in one draw call.

Coordinates are pixels of the current framebuffer with (0, 0) at the top-left and y down. Each shape is
one instance of a quad; the fragment shader evaluates the shape's signed distance, so edges stay smooth at
any size and rotation. An instance is 11 float32 values (see ``INSTANCE_DTYPE``)::

    centre x, y (px) | width, height (px) | rotation (rad, clockwise) | r, g, b, a (0..1, straight) |
    shape id (Shape) | param (per shape, below)

Shape params: RECT corner radius px; ARROW dark rim width px (0 none); RECEPTOR outline width px
(0 = 8% of size); MINE spike count (0 = 8); HOLD roll stripe period px (0 = plain hold); CIRCLE ring width
px (0 = filled). Arrows point left at rotation 0; ``PANEL_ROTATIONS`` turns them for each panel.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from enum import IntEnum
from typing import TYPE_CHECKING

import numpy as np
from OpenGL import GL

from game.chart.pads import DANCE_SINGLE
from game.render.context import STRAIGHT_ALPHA

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.textures import Texture


class Shape(IntEnum):
    """Shape ids understood by shaders/batch2d.frag."""

    RECT = 0
    ARROW = 1
    RECEPTOR = 2
    MINE = 3
    HOLD = 4
    CIRCLE = 5
    TEXTURED = 6  # the texture bound by draw_textured; also usable in instance arrays after texture.use(0)


INSTANCE_DTYPE = np.dtype([
    ("center", "<f4", 2),
    ("size", "<f4", 2),
    ("rotation", "<f4"),
    ("color", "<f4", 4),
    ("shape", "<f4"),
    ("param", "<f4"),
])
FLOATS_PER_INSTANCE = 11
INSTANCE_LAYOUT = "2f 2f 1f 4f 1f 1f /i"
INSTANCE_ATTRIBUTES = ("i_center", "i_size", "i_rotation", "i_color", "i_shape", "i_param")
# rotation of a left-pointing arrow for each panel of the pad layout; y is down, angles clockwise
PANEL_ROTATIONS = DANCE_SINGLE.rotations
FULL_UV = (0.0, 0.0, 1.0, 1.0)


def pack_instances(centers: np.ndarray | Sequence, sizes: np.ndarray | Sequence | float,
                   rotations: np.ndarray | Sequence | float = 0.0,
                   colors: np.ndarray | Sequence = (1.0, 1.0, 1.0, 1.0),
                   shapes: np.ndarray | Sequence | int = Shape.RECT,
                   params: np.ndarray | Sequence | float = 0.0) -> np.ndarray:
    """An (N, 11) float32 instance array from per-field values, broadcast against N centres.

    ``sizes`` may be a scalar (square), (2,) or (N, 2); ``colors`` (4,) or (N, 4); the rest scalar or (N,).
    """
    centers = np.asarray(centers, dtype=np.float32).reshape(-1, 2)
    n = centers.shape[0]
    sizes = np.asarray(sizes, dtype=np.float32)
    out = np.empty((n, FLOATS_PER_INSTANCE), dtype=np.float32)
    out[:, 0:2] = centers
    out[:, 2:4] = sizes[..., None] if sizes.ndim in (0, 1) and sizes.shape != (2,) else sizes
    out[:, 4] = rotations
    out[:, 5:9] = colors
    out[:, 9] = shapes
    out[:, 10] = params
    return out


def as_instance_floats(instances: np.ndarray) -> np.ndarray:
    """View or convert ``instances`` (INSTANCE_DTYPE records or (N, 11) numbers) as (N, 11) float32."""
    arr = np.asarray(instances)
    if arr.dtype == INSTANCE_DTYPE:
        return np.ascontiguousarray(arr).view(np.float32).reshape(-1, FLOATS_PER_INSTANCE)
    if arr.dtype.names is not None or arr.ndim != 2 or arr.shape[1] != FLOATS_PER_INSTANCE:
        raise ValueError(f"Batch2D instances must be INSTANCE_DTYPE records or an (N, {FLOATS_PER_INSTANCE}) "
                         f"array, got shape {arr.shape} of {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.float32)


class Batch2D:
    """Draws instance arrays of shapes, and textured quads, with alpha blending and no depth test."""

    def __init__(self, ctx: RenderContext, program_name: str = "batch2d", capacity: int = 256):
        self.ctx = ctx
        self.program = ctx.load_program(program_name)
        self.instances = ctx.buffer(reserve=capacity * INSTANCE_DTYPE.itemsize, dynamic=True,
                                    label="batch2d:instances")
        self.vertex_array = ctx.vertex_array(self.program, [(self.instances, INSTANCE_LAYOUT,
                                                             *INSTANCE_ATTRIBUTES)],
                                             mode=GL.GL_TRIANGLE_STRIP, label="batch2d")
        self.program["u_texture"] = 0
        self.program["u_uv_rect"] = FULL_UV
        self._one = np.zeros((1, FLOATS_PER_INSTANCE), dtype=np.float32)
        self._pending: list[np.ndarray] | None = None  # a list inside ``batched``: draws waiting to be made

    @contextmanager
    def batched(self) -> Iterator[None]:
        """Inside the block, ``draw`` calls collect into one instanced call, made before the next textured
        quad and at the end of the block: the painter's order stays, the draw and upload calls shrink (the
        arrow track: ~10 draws a frame to the number of its texts + 1). Nothing may draw into the framebuffer
        by other means inside the block. Blocks do not nest."""
        if self._pending is not None:
            raise RuntimeError("Batch2D.batched blocks do not nest")
        self._pending = []
        try:
            yield
            self.flush()
        finally:
            self._pending = None

    def flush(self) -> None:
        """Make the draws collected inside ``batched`` (none outside it)."""
        if self._pending:
            floats = self._pending[0] if len(self._pending) == 1 else np.concatenate(self._pending)
            self._pending.clear()
            self._draw(floats, FULL_UV)

    def draw(self, instances: np.ndarray) -> None:
        """Draw every instance with one instanced call into the current framebuffer (or collect them, inside
        ``batched``); instances with Shape.TEXTURED sample what is on texture unit 0 now (inside ``batched``
        they are drawn at once, after what was collected)."""
        floats = as_instance_floats(instances)
        if not floats.shape[0]:
            return
        if not np.isfinite(floats).all():
            bad = int(np.flatnonzero(~np.isfinite(floats).all(axis=1))[0])
            raise ValueError(f"Batch2D instance {bad} has a non-finite value: {floats[bad].tolist()}")
        if self._pending is None:
            self._draw(floats, FULL_UV)
        elif (floats[:, 9] == Shape.TEXTURED).any():
            self.flush()
            self._draw(floats, FULL_UV)
        else:
            self._pending.append(floats.copy())  # the caller may reuse its array before the flush

    def draw_textured(self, texture: Texture, rect: Sequence[float],
                      color: Sequence[float] = (1.0, 1.0, 1.0, 1.0), uv: Sequence[float] = FULL_UV,
                      rotation: float = 0.0) -> None:
        """Draw ``texture`` into ``rect`` = (x, y, w, h) pixels, tinted by ``color``.

        ``uv`` = (u0, v0, u1, v1) picks the texture area at the rect's top-left and bottom-right; textures
        rendered by GL (row 0 at the bottom) are shown upright with uv = (0, 1, 1, 0).
        """
        x, y, w, h = rect
        one = self._one
        one[0, 0:2] = (x + 0.5 * w, y + 0.5 * h)
        one[0, 2:4] = (w, h)
        one[0, 4] = rotation
        one[0, 5:9] = color
        one[0, 9] = Shape.TEXTURED
        self.flush()  # what was drawn before lies under the quad
        texture.use(0)
        self._draw(one, tuple(float(v) for v in uv))

    def _draw(self, floats: np.ndarray, uv: tuple[float, ...]) -> None:
        ctx = self.ctx
        ctx.enable(GL.GL_BLEND)
        ctx.blend_func(*STRAIGHT_ALPHA)
        ctx.disable(GL.GL_DEPTH_TEST, GL.GL_CULL_FACE)
        self.instances.orphan_write(floats)
        viewport = ctx.viewport
        self.program["u_viewport"] = (float(viewport[2]), float(viewport[3]))
        self.program["u_uv_rect"] = uv
        self.vertex_array.render(vertices=4, instances=floats.shape[0])

    def release(self) -> None:
        """Release the program, buffer and vertex array."""
        self.vertex_array.release()
        self.instances.release()
        self.program.release()
