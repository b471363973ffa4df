"""Render the dancer on a stage to PNG frames, and time its per-frame cost (offscreen).

``python -m game.render.dancer_frames OUT_DIR [--song NAME] [--difficulty Medium] [--stage simple]
[--start 10] [--seconds 2] [--fps 30] [--size 480x360] [--effect toon]`` writes ``frame_XXXX.png`` with
a strip of four squares on top (left, down, up, right) that fill when a note of the chart hits in that
frame, so one can check that the feet land on the arrows' panels as the arrows hit. It prints the
dancer's cost per frame: CPU pose and items, and the whole frame with and without the dancer.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image, ImageDraw

from game.chart.notes import PANELS, NoteTrack
from game.messages import quoted

if TYPE_CHECKING:
    from game.chart.song import Chart
    from game.render.context import RenderContext
    from game.render.dancer_view import DancerView
    from game.render.stage_renderer import StageRenderer

__all__ = ["render_dancer_frames", "frame_cost", "main"]

HIT_WINDOW = 0.5  # a note "hits in a frame" within half a frame of the frame's time
_COLORS = ((190, 60, 215), (50, 165, 240), (60, 215, 90), (240, 140, 40))


def _strip(image: Image.Image, notes: NoteTrack, t: float, frame_s: float) -> None:
    """The four hit squares: filled for panels whose note time is within half a frame of ``t``."""
    draw = ImageDraw.Draw(image)
    near = np.abs(notes.time - t) <= HIT_WINDOW * frame_s
    side = max(8, image.width // 24)
    for p in range(PANELS):
        box = (4 + p * (side + 3), 4, 4 + p * (side + 3) + side, 4 + side)
        draw.rectangle(box, outline=_COLORS[p], width=2, fill=_COLORS[p] if near[notes.panel == p].any() else None)
    draw.text((4 + 4 * (side + 3) + 4, 4), f"{t:8.3f} s", fill=(255, 255, 255))


def _draw(ctx: RenderContext, stage: StageRenderer, view: DancerView, t: float, size: tuple[int, int],
          target: object) -> None:
    target.use()
    stage.render(t, size, view.items(t))


def render_dancer_frames(ctx: RenderContext, stage: StageRenderer, view: DancerView, chart: Chart,
                         times: Sequence[float], out_dir: Path, size: tuple[int, int] = (480, 360)) -> list[Path]:
    """Render the dancer at each song time to ``out_dir/frame_XXXX.png`` (with the hit strip)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    color = ctx.texture2d(size, 4, label="dancer-frames:color")
    depth = ctx.renderbuffer(size, "depth24")
    target = ctx.framebuffer([color], depth)
    frame_s = float(np.median(np.diff(times))) if len(times) > 1 else 1.0 / 30.0
    paths = []
    try:
        for k, t in enumerate(times):
            _draw(ctx, stage, view, float(t), size, target)
            image = Image.fromarray(target.read(3))
            _strip(image, chart.notes, float(t), frame_s)
            path = out_dir / f"frame_{k:04d}.png"
            image.save(path)
            paths.append(path)
    finally:
        for obj in (target, depth, color):
            obj.release()
    return paths


def frame_cost(ctx: RenderContext, stage: StageRenderer, view: DancerView, times: Sequence[float],
               size: tuple[int, int]) -> dict[str, float]:
    """Milliseconds per frame (medians): pose + items on the CPU, frame without and with the dancer."""
    color = ctx.texture2d(size, 4, label="dancer-cost:color")
    depth = ctx.renderbuffer(size, "depth24")
    target = ctx.framebuffer([color], depth)
    cpu, bare, full = [], [], []
    try:
        target.use()
        for t in times:
            start = time.perf_counter()
            items = view.items(float(t))
            cpu.append(time.perf_counter() - start)
            start = time.perf_counter()
            stage.render(float(t), size)
            ctx.gl.glFinish()
            bare.append(time.perf_counter() - start)
            start = time.perf_counter()
            stage.render(float(t), size, view.items(float(t)) if items else ())
            ctx.gl.glFinish()
            full.append(time.perf_counter() - start)
    finally:
        for obj in (target, depth, color):
            obj.release()
    ms = {name: 1e3 * float(np.median(v)) for name, v in (("cpu_pose_items", cpu), ("frame_without", bare),
                                                            ("frame_with", full))}
    ms["dancer_extra"] = ms["frame_with"] - ms["frame_without"]
    return ms


def build_parser() -> argparse.ArgumentParser:
    """The command line described in the module docstring."""
    from game.cli_args import Number, Parser, Size, output_dir

    parser = Parser(prog="python -m game.render.dancer_frames", description=__doc__.splitlines()[0])
    parser.add_argument("out", type=output_dir)
    parser.add_argument("--song", default="Night Circuit")
    parser.add_argument("--difficulty", default="Medium")
    parser.add_argument("--stage", default="simple")
    parser.add_argument("--effect", default=None)
    parser.add_argument("--start", type=Number(0.0, 86400.0), default=10.0)
    parser.add_argument("--seconds", type=Number(0.0, 60.0, open_lo=True), default=2.0)
    parser.add_argument("--fps", type=Number(1.0, 240.0), default=30.0)
    parser.add_argument("--size", type=Size(), default=(480, 360))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Render the frames the arguments ask for (see the module docstring)."""
    args = build_parser().parse_args(argv)
    size = args.size

    from game.chart.library import find_song, scan_songs
    from game.dancer.layout import placement_of
    from game.dancer.motion import DancerMotion
    from game.paths import BUNDLED_SONGS
    from game.render.dancer_view import DancerView
    from game.render.stage_renderer import StageRenderer
    from game.render.window import Window
    from game.stages import find_stage

    songs, _ = scan_songs([BUNDLED_SONGS])
    song = find_song(songs, args.song)
    chart = next((c for c in song.charts if c.difficulty.casefold() == args.difficulty.casefold()), None) if song \
        else None
    if chart is None:
        print(f"no chart {quoted(args.difficulty, 40)} of song {quoted(args.song, 80)}", file=sys.stderr)
        return 2
    window = Window.create(size=size, headless=True, vsync=False)
    try:
        ctx = window.ctx
        stage = StageRenderer(ctx, find_stage(args.stage), args.effect)
        view = DancerView(ctx, DancerMotion.from_chart(chart), placement_of(stage.descriptor.dancer))
        try:
            times = args.start + np.arange(int(args.seconds * args.fps)) / args.fps
            paths = render_dancer_frames(ctx, stage, view, chart, times, args.out, size)
            print(f"{len(paths)} frames in {args.out}")
            print(frame_cost(ctx, stage, view, times[:20], size))
        finally:
            view.release()
            stage.release()
    finally:
        window.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
