"""The ``stages`` and ``render`` commands: list the stages, or render one frame of a stage to a PNG.

``stages --composition`` measures how each stage frames its dancer along its camera's path
(``game.render.composition``: size, lanes, occlusion, light), danced by every bundled chart, against the
arrow lanes of the track view for one and two players, and prints a table and any rule it breaks.

``render`` runs offscreen (SDL offscreen + EGL) whatever the environment, into a 4x multisampled
framebuffer that is resolved and read back. Bad stages, models or effect parameters print one line
naming the file or the effect and exit with status 2; no GL at all exits with 1.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from game.atomic import write_png_atomic
from game.cli_args import say
from game.stages import (
    BUNDLED_STAGES,
    BrokenStage,
    ModelError,
    StageDescriptor,
    StageError,
    find_stage,
    scan_stages,
    stage_counts,
)

if TYPE_CHECKING:
    from game.render.context import RenderContext

DEFAULT_RENDER_SIZE = (1280, 720)
MSAA_SAMPLES = 4


def stage_dirs(args: argparse.Namespace) -> list[Path]:
    """The bundled stages first, then every ``--stages-dir`` given."""
    return [BUNDLED_STAGES, *(getattr(args, "stages_dir", None) or [])]


def lane_spans(size: tuple[int, int], players: int) -> list[tuple[float, float]]:
    """The pixel spans across the width of the arrow lanes the track view draws for ``players`` players."""
    from types import SimpleNamespace

    from game.screens.track_view import TrackLayout

    frame = SimpleNamespace(width=size[0], height=size[1])  # the layout reads only the frame's size
    layouts = [TrackLayout(frame, player, players) for player in range(players)]
    return [(layout.left, layout.left + layout.width) for layout in layouts]


def bundled_motions() -> list:
    """A DancerMotion for every chart of the bundled songs."""
    from game.chart.library import scan_songs
    from game.dancer.motion import DancerMotion
    from game.paths import BUNDLED_SONGS

    songs, _ = scan_songs([BUNDLED_SONGS])
    return [DancerMotion.from_chart(chart) for song in songs for chart in song.charts]


COMPOSITION_COLUMNS = (("min_height_1p", "height 1P", "{:.2f}"), ("min_height_2p", "height 2P", "{:.2f}"),
                       ("min_clearance_1p", "lanes 1P px", "{:.0f}"), ("min_clearance_2p", "lanes 2P px", "{:.0f}"),
                       ("max_occluded", "occluded", "{:.2f}"), ("max_mat_occluded", "mat occluded", "{:.2f}"),
                       ("min_lit", "lit", "{:.2f}"), ("max_facing_deg", "turned deg", "{:.0f}"),
                       ("max_light_side_deg", "light side deg", "{:.0f}"), ("mat_above_m", "mat above m", "{:.3f}"))


def cmd_composition(args: argparse.Namespace, stages: list[StageDescriptor]) -> int:
    """Print the composition table of ``stages`` at ``args.size``, then the rules they break; 1 if any."""
    from game.render.composition import compose

    size = tuple(args.size)
    motions = bundled_motions()
    lanes = {players: lane_spans(size, players) for players in (1, 2)}
    print(f"| stage ({size[0]}x{size[1]}) | " + " | ".join(title for _, title, _ in COMPOSITION_COLUMNS) + " |")
    print("|---" * (len(COMPOSITION_COLUMNS) + 1) + "|")
    problems = []
    for stage in stages:
        composition = compose(stage, motions, size, lanes)
        figures = composition.figures()
        print(f"| {stage.name} | " + " | ".join(form.format(figures[key]) for key, _, form in COMPOSITION_COLUMNS)
              + " |")
        problems += composition.problems()
    for line in problems:
        print(f"BAD {line}")
    return 1 if problems else 0


def cmd_stages(args: argparse.Namespace) -> int:
    """Print each stage with its effect and model statistics, then the broken ones with their reason."""
    stages, broken = scan_stages(stage_dirs(args))
    if getattr(args, "composition", False):
        return cmd_composition(args, stages)
    usable = 0
    for stage in stages:
        try:
            vertices, triangles = stage_counts(stage)
        except ModelError as exc:  # the message names the model file
            broken.append(BrokenStage(stage.path, str(exc)))
            continue
        usable += 1
        models = len(stage.models)
        print(f"{stage.name}: \"{stage.title}\", effect {stage.effect}, {models} model{'s' * (models != 1)}, "
              f"{vertices} vertices, {triangles} triangles")
    for item in broken:
        print(f"BROKEN {item.path}: {item.reason}")
    print(f"{usable} stages, {len(broken)} broken")
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    """Render ``args.stage`` at ``args.time`` seconds to ``args.out`` (PNG), offscreen."""
    from game.render.effects import EffectError
    from game.render.shaders import ShaderError
    from game.render.window import GLUnavailableError, Window

    try:
        stage = find_stage(args.stage, stage_dirs(args))
    except StageError as exc:
        say(str(exc))
        return 2
    params = {}
    if getattr(args, "shadow_size", None) is not None:
        params["map_size"] = args.shadow_size
    if getattr(args, "filter", None) is not None:
        params["filter"] = args.filter
    size = tuple(args.size) if getattr(args, "size", None) else DEFAULT_RENDER_SIZE
    try:
        window = Window.create(size=size, title="cam2dance render", headless=True, vsync=False)
    except GLUnavailableError as exc:
        say(str(exc))
        return 1
    try:
        image, passes = _render_frame(window.ctx, stage, getattr(args, "effect", None), params, size,
                                      float(getattr(args, "time", 0.0) or 0.0), getattr(args, "players", 1))
    except (StageError, ModelError, EffectError, ShaderError) as exc:
        say(str(exc))
        return 2
    finally:
        window.close()
    out = Path(args.out)
    write_png_atomic(out, image)
    print(f"{out}: stage {stage.name}, effect {getattr(args, 'effect', None) or stage.effect}, "
          f"{size[0]}x{size[1]}, passes {', '.join(passes)}")
    return 0


def _render_frame(ctx: RenderContext, stage: StageDescriptor, effect: str | None, params: dict,
                  size: tuple[int, int], t: float, players: int = 1) -> tuple[np.ndarray, list[str]]:
    """One frame of ``stage`` in a multisampled offscreen target, framed for ``players`` players: (RGB image,
    passes run)."""
    from game.render.stage_renderer import StageRenderer

    made = []
    renderer = None
    try:
        color = ctx.renderbuffer(size, "rgba8", samples=MSAA_SAMPLES, label="render:msaa-color")
        made.append(color)
        depth = ctx.renderbuffer(size, "depth24", samples=MSAA_SAMPLES, label="render:msaa-depth")
        made.append(depth)
        target = ctx.framebuffer([color], depth, label="render:msaa")
        made.append(target)
        resolved_color = ctx.texture2d(size, 4, label="render:color")
        made.append(resolved_color)
        resolved = ctx.framebuffer([resolved_color], label="render:resolved")
        made.append(resolved)
        renderer = StageRenderer(ctx, stage, effect, params)
        target.use()
        passes = renderer.render(t, size, players=players)
        target.blit_to(resolved)
        return resolved.read(3), passes
    finally:
        if renderer is not None:
            renderer.release()
        for obj in reversed(made):
            obj.release()


COMMANDS = {"stages": "cmd_stages", "render": "cmd_render"}
OFFSCREEN = frozenset({"render"})  # never opens a window
ORDER = 20
MAX_SONG_S = 86400.0  # a song time option (a day: longer than any song)


def register(sub: argparse._SubParsersAction) -> None:
    """The ``stages`` and ``render`` sub-commands."""
    from game.cli_args import Integer, Number, Size, output_file, stages_args

    p = sub.add_parser("stages", help="list stages, their effect and model statistics")
    stages_args(p)
    p.add_argument("--composition", action="store_true",
                   help="measure how each stage frames its dancer along its camera path, against the arrow lanes")
    p.add_argument("--size", type=Size(), default=DEFAULT_RENDER_SIZE, help="frame size WxH for --composition")
    p = sub.add_parser("render", help="render one frame of a stage offscreen to a PNG")
    stages_args(p)
    p.add_argument("--stage", required=True, help="stage name (see the stages command)")
    p.add_argument("--effect", default=None, help="override the stage's effect: phong, toon, shadow")
    p.add_argument("--shadow-size", type=Integer(256, 4096), default=None, help="shadow map size: 256 to 4096")
    p.add_argument("--filter", default=None, help="shadow filter: none, bilinear, gauss3, poisson, pcss")
    p.add_argument("--size", type=Size(), default=(1280, 720), help="image size WxH")
    p.add_argument("--time", type=Number(0.0, MAX_SONG_S), default=0.0,
                   help="song time in seconds (moves the camera)")
    p.add_argument("--players", type=Integer(1, 2), default=1,
                   help="frame the picture for this many players' arrow lanes (the stage's camera.screen_x)")
    p.add_argument("--out", type=output_file, required=True, help="the PNG to write")
