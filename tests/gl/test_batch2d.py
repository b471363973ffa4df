"""Batch2D: shapes land on the expected pixels, one instanced draw per call, clean frames."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from game.render.batch2d import INSTANCE_DTYPE, PANEL_ROTATIONS, Batch2D, Shape, pack_instances
from game.render.context import RenderContext
from game.render.text import TextRenderer

BACKGROUND = (0.5, 0.5, 0.5, 1.0)
RED = (1.0, 0.0, 0.0, 1.0)


@pytest.fixture(scope="module")
def batch(gl_window):
    batch = Batch2D(gl_window.ctx)
    yield batch
    batch.release()


def render(ctx: RenderContext, batch: Batch2D, instances: np.ndarray, background=(0.0, 0.0, 0.0, 1.0)):
    ctx.screen.clear(background)
    batch.draw(instances)
    return ctx.screen.read_rgb()


def one(shape: Shape, center, size, rotation=0.0, color=RED, param=0.0) -> np.ndarray:
    return pack_instances([center], size, rotation, color, shape, param)


def test_rect_covers_exactly_its_area(ctx: RenderContext, batch: Batch2D) -> None:
    image = render(ctx, batch, one(Shape.RECT, (60, 40), (40, 20)))
    covered = image[..., 0] > 0
    assert covered.sum() == 40 * 20
    rows, cols = np.nonzero(covered)
    assert (rows.min(), rows.max(), cols.min(), cols.max()) == (30, 49, 40, 79)  # y down from the top-left
    assert tuple(image[40, 60]) == (255, 0, 0)


def test_rotated_rect_keeps_its_area(ctx: RenderContext, batch: Batch2D) -> None:
    image = render(ctx, batch, one(Shape.RECT, (100, 90), (60, 30), rotation=math.pi / 4))
    assert image[..., 0].sum() / 255 == pytest.approx(60 * 30, rel=0.01)
    assert image[90 + 20, 100 + 20, 0] == 255  # +x turned clockwise on screen: towards down-right
    assert image[90 - 20, 100 + 20, 0] == 0


def test_circle_colour_and_ring(ctx: RenderContext, batch: Batch2D) -> None:
    disc = pack_instances([(50, 50), (150, 50)], 40, 0.0, [(0.0, 1.0, 0.0, 1.0), (0.0, 0.0, 1.0, 1.0)],
                          Shape.CIRCLE, [0.0, 4.0])
    image = render(ctx, batch, disc)
    assert tuple(image[50, 50]) == (0, 255, 0)
    assert image[..., 1].sum() / 255 == pytest.approx(math.pi * 20**2, rel=0.02)
    assert tuple(image[50, 150]) == (0, 0, 0)  # ring: hollow centre
    assert image[..., 2].sum() / 255 == pytest.approx(math.pi * (20**2 - 16**2), rel=0.04)


def coverage_mask(ctx: RenderContext, batch: Batch2D, shape: Shape, rotation: float, param=0.0) -> np.ndarray:
    return render(ctx, batch, one(shape, (96, 96), 64, rotation, param=param))[..., 0] / 255.0


@pytest.mark.parametrize("panel, direction", [(0, (-1, 0)), (1, (0, 1)), (2, (0, -1)), (3, (1, 0))])
def test_arrow_points_towards_its_panel(ctx: RenderContext, batch: Batch2D, panel, direction) -> None:
    mask = coverage_mask(ctx, batch, Shape.ARROW, PANEL_ROTATIONS[panel])
    dx, dy = direction
    # the head (wide) end lies in the pointing direction, the narrow shaft behind it
    head = mask[96 + dy * 6 - 2:96 + dy * 6 + 2, :] if dy else mask[:, 96 + dx * 6 - 2:96 + dx * 6 + 2]
    tail = mask[96 - dy * 22 - 2:96 - dy * 22 + 2, :] if dy else mask[:, 96 - dx * 22 - 2:96 - dx * 22 + 2]
    assert head.sum() > 2.0 * tail.sum() > 0
    assert mask[96 + dy * 28, 96 + dx * 28] > 0.5  # near the tip
    assert mask[96 - dy * 20 + dx * 20, 96 - dx * 20 + dy * 20] == 0  # beside the shaft


def test_arrow_coverage_differs_between_rotations_not_its_area(ctx: RenderContext, batch: Batch2D) -> None:
    masks = [coverage_mask(ctx, batch, Shape.ARROW, rotation) for rotation in PANEL_ROTATIONS]
    areas = [m.sum() for m in masks]
    assert max(areas) == pytest.approx(min(areas), rel=0.01)
    assert 0.35 * 64**2 < areas[0] < 0.6 * 64**2
    for i in range(4):
        for j in range(i + 1, 4):
            assert np.abs(masks[i] - masks[j]).sum() > 0.3 * areas[0]


def test_receptor_is_an_outline_of_the_arrow(ctx: RenderContext, batch: Batch2D) -> None:
    arrow = coverage_mask(ctx, batch, Shape.ARROW, 0.0)
    receptor = coverage_mask(ctx, batch, Shape.RECEPTOR, 0.0, param=4.0)
    assert receptor[96, 110] == pytest.approx(0.15, abs=0.01)  # faint fill inside the shaft
    strong = receptor > 0.5
    assert strong.sum() < 0.6 * arrow.sum()
    assert np.all(arrow[strong] > 0.4)  # the outline stays on the arrow's silhouette
    assert ((receptor > 0) ^ (arrow > 0)).sum() < 0.03 * arrow.sum()


def test_mine_has_spikes_and_a_dark_core(ctx: RenderContext, batch: Batch2D) -> None:
    image = render(ctx, batch, one(Shape.MINE, (96, 96), 64, color=RED), background=BACKGROUND)
    radius = 0.45 * 64
    on_spike = image[96, round(96 + radius)]
    between = image[round(96 + radius * math.sin(math.pi / 8)), round(96 + radius * math.cos(math.pi / 8))]
    assert on_spike[0] > 200 and on_spike[1] < 100
    assert tuple(between) == (128, 128, 128)
    assert image[96, 96 + 15].max() < 60  # dark core
    assert image[96, 96].min() > 180  # light centre


def test_hold_stripes_only_for_rolls(ctx: RenderContext, batch: Batch2D) -> None:
    holds = pack_instances([(60, 96), (160, 96)], (40, 160), 0.0, RED, Shape.HOLD, [0.0, 16.0])
    image = render(ctx, batch, holds)
    plain, roll = image[20:170, 60, 0].astype(int), image[20:170, 160, 0].astype(int)
    assert plain.max() - plain.min() <= 1
    assert roll.max() - roll.min() > 80
    assert np.count_nonzero(np.diff(roll > (roll.max() + roll.min()) / 2)) >= 10  # period 16 px * sqrt(2)


def test_one_instanced_draw_per_call_and_buffer_reused(ctx: RenderContext, batch: Batch2D) -> None:
    rng = np.random.default_rng(1)
    many = pack_instances(rng.uniform(0, 190, (200, 2)), rng.uniform(8, 48, (200, 2)), rng.uniform(0, 6, 200),
                          rng.uniform(0.2, 1, (200, 4)), rng.integers(0, 6, 200), 0.0)
    buffers_before = ctx.stats()["buffer"]["created"]
    name = batch.instances.glo
    ctx.screen.clear()
    ctx.begin_frame()
    batch.draw(many)
    stats = ctx.frame_stats()
    assert stats["draw_calls"] == 1 and stats["by_function"]["glDrawArraysInstanced"] == 1
    assert stats["gl_calls"] <= 6
    batch.draw(np.repeat(many, 10, axis=0))  # grows the storage of the same buffer
    assert batch.instances.glo == name and batch.instances.capacity >= 2000 * INSTANCE_DTYPE.itemsize
    assert ctx.stats()["buffer"]["created"] == buffers_before


def test_batched_draws_are_one_call_in_the_painters_order(ctx: RenderContext, batch: Batch2D) -> None:
    under = one(Shape.RECT, (60, 60), (80, 80), color=(0.0, 0.0, 1.0, 1.0))
    middle = one(Shape.RECT, (60, 60), (40, 40), color=(0.0, 1.0, 0.0, 0.5))
    over = one(Shape.CIRCLE, (60, 60), 20, color=RED)
    white = ctx.texture2d((1, 1), data=np.full((1, 1, 4), 255, np.uint8), filter="nearest")

    def scene(batched: bool) -> tuple[np.ndarray, int]:
        ctx.screen.clear((0.0, 0.0, 0.0, 1.0))
        ctx.begin_frame()
        if batched:
            with batch.batched():
                batch.draw(under)
                batch.draw(middle)
                batch.draw_textured(white, (90, 90, 20, 20))  # over the first two, under the circle
                batch.draw(one(Shape.RECT, (100, 100), (10, 10), color=RED))
                batch.draw(over)
        else:
            for part in (under, middle):
                batch.draw(part)
            batch.draw_textured(white, (90, 90, 20, 20))
            batch.draw(one(Shape.RECT, (100, 100), (10, 10), color=RED))
            batch.draw(over)
        return ctx.screen.read_rgb(), ctx.frame_stats()["draw_calls"]

    try:
        separate, separate_draws = scene(False)
        together, together_draws = scene(True)
    finally:
        white.release()
    assert np.array_equal(separate, together)
    assert (separate_draws, together_draws) == (5, 3)  # [under, middle], textured, [rect, circle]
    assert tuple(together[60, 60]) == (255, 0, 0) and together[40, 40, 1] > 100  # blended green over blue
    with pytest.raises(RuntimeError, match="do not nest"), batch.batched(), batch.batched():
        pass
    batch.flush()  # outside a block: nothing pending, nothing drawn


def test_structured_records_match_float_rows(ctx: RenderContext, batch: Batch2D) -> None:
    rows = pack_instances([(40, 40), (120, 80)], (30, 50), [0.3, 2.0], RED, [Shape.ARROW, Shape.RECT], 3.0)
    records = np.zeros(2, dtype=INSTANCE_DTYPE)
    records["center"], records["size"], records["rotation"] = rows[:, 0:2], rows[:, 2:4], rows[:, 4]
    records["color"], records["shape"], records["param"] = rows[:, 5:9], rows[:, 9], rows[:, 10]
    assert np.array_equal(render(ctx, batch, records), render(ctx, batch, rows))


def test_bad_instances_raise(batch: Batch2D) -> None:
    with pytest.raises(ValueError, match=r"\(N, 11\)"):
        batch.draw(np.zeros((3, 10), np.float32))
    bad = pack_instances([(1, 1), (2, 2)], 4)
    bad[1, 4] = np.nan
    with pytest.raises(ValueError, match="instance 1 has a non-finite value"):
        batch.draw(bad)


def test_draw_textured_keeps_rows_top_first(ctx: RenderContext, batch: Batch2D) -> None:
    pixels = np.array([[[255, 0, 0, 255], [0, 255, 0, 255]],
                       [[0, 0, 255, 255], [255, 255, 255, 255]]], np.uint8)
    texture = ctx.texture2d((2, 2), data=pixels, filter="nearest")
    ctx.screen.clear()
    batch.draw_textured(texture, (10, 20, 40, 40))
    image = ctx.screen.read_rgb()
    assert [tuple(image[y, x]) for y, x in ((25, 15), (25, 45), (55, 15), (55, 45))] == [
        (255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 255)]
    assert image[..., :].any(axis=2).sum() == 40 * 40
    batch.draw_textured(texture, (10, 20, 40, 40), uv=(0, 1, 1, 0))  # flipped vertically
    assert tuple(ctx.screen.read_rgb()[25, 15]) == (0, 0, 255)


def track_frame(ctx: RenderContext, batch: Batch2D, text: TextRenderer) -> np.ndarray:
    """A DDR track: receptors, hold and roll bodies under their heads, arrows in 4 directions, a mine."""
    lanes = [30 + 50 * i for i in range(4)]
    colors = [(0.85, 0.25, 0.85, 1.0), (0.25, 0.6, 1.0, 1.0), (0.25, 0.6, 1.0, 1.0), (0.85, 0.25, 0.85, 1.0)]
    parts = [
        pack_instances([(x, 36) for x in lanes], 46, PANEL_ROTATIONS, (0.75, 0.75, 0.8, 1.0), Shape.RECEPTOR),
        pack_instances([(lanes[1], 130), (lanes[2], 140)], (30, 90), 0.0, [(0.3, 0.9, 0.4, 0.85),
                       (1.0, 0.8, 0.25, 0.85)], Shape.HOLD, [0.0, 10.0]),
        pack_instances([(x, 84 + 14 * i) for i, x in enumerate(lanes)], 46, PANEL_ROTATIONS, colors,
                       Shape.ARROW, 2.5),
        one(Shape.MINE, (lanes[3], 160), 40, 0.4, (0.95, 0.2, 0.2, 1.0)),
        # degenerate instances must leave no trace
        pack_instances([(20, 180), (230, 20)], [(0, 20), (20, 0)], 0.0, (1, 1, 1, 1), Shape.ARROW, 0),
    ]
    ctx.screen.clear(BACKGROUND[:3] + (1.0,))
    batch.draw(np.vstack(parts))
    text.draw("COMBO 42", 105, 186, 20, (1.0, 1.0, 0.5, 1.0), anchor="midbottom")
    return ctx.screen.read_rgb()


def test_track_frame_has_no_garbage(ctx: RenderContext, batch: Batch2D) -> None:
    text = TextRenderer(ctx, batch)
    first, second = track_frame(ctx, batch, text), track_frame(ctx, batch, text)
    text.release()
    if os.environ.get("CAM2DANCE_CHECK_PNG"):  # to look at the frame: CAM2DANCE_CHECK_PNG=/tmp/x.png
        from PIL import Image

        Image.fromarray(first).save(os.environ["CAM2DANCE_CHECK_PNG"])
    assert np.array_equal(first, second)  # deterministic: no uninitialised memory or NaN noise
    # NaNs in a shader come out as black; every colour used here is far from black
    assert first.min(axis=2).max() > 0 and (first.max(axis=2) < 12).sum() == 0
    background = np.all(first == 128, axis=2)
    assert background[:, 210:].all() and background[185:, :].all()  # outside the lanes and the text
    assert 0.2 < 1.0 - background.mean() < 0.6
