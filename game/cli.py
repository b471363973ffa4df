"""Command line: play (default), solo, songs, demo and the tool commands. ``run_game.py`` only calls :func:`main`."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import os
import sys

from game.cli_args import Integer, Number, Parser, Size, input_file, output_dir, output_file, path_arg

MAX_FPS = 1000.0  # frames per second of a headless demo's clock
MAX_FRAMES = 10**9
MAX_SONG_S = 86400.0  # a song time option (a day: longer than any song)
OFFSCREEN_COMMANDS = frozenset({"render", "calibrate", "tracker-check", "bench", "tour"})  # never open a window
# command -> (module, function): the module is imported only when its command runs (pygame, GL, librosa are heavy)
HANDLERS = {
    "play": ("game.commands", "cmd_play"), "solo": ("game.commands", "cmd_solo"),
    "songs": ("game.commands", "cmd_songs"), "demo": ("game.demo", "cmd_demo"),
    "stages": ("game.render_commands", "cmd_stages"), "render": ("game.render_commands", "cmd_render"),
    "build-assets": ("game.build_assets", "cmd_build_assets"), "calibrate": ("game.tracker_commands", "cmd_calibrate"),
    "tracker-check": ("game.tracker_commands", "cmd_tracker_check"),
    "autochart": ("game.autochart_command", "cmd_autochart"), "bench": ("game.bench.command", "cmd_bench"),
    "tour": ("game.tour", "cmd_tour"),
}


def _songs_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--songs-dir", action="append", type=path_arg, default=[],
                   help="a StepMania Songs/ folder (repeatable); the bundled songs are always included")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="cam2dance", description="Cam2Dance, an open-source dance game.")
    sub = parser.add_subparsers(dest="command")
    for name, text in (("play", "play in a window (default)"), ("solo", "play with the keyboard, no cameras")):
        p = sub.add_parser(name, help=text)
        _songs_args(p)
        p.add_argument("--size", type=Size(), default=None, help="window size WxH")
        p.add_argument("--headless", action="store_true", help="render offscreen (no window)")
        p.add_argument("--max-frames", type=Integer(0, MAX_FRAMES), default=None,
                       help="quit after N frames (for checks)")
        _stage_choice_args(p)
    p = sub.add_parser("songs", help="list songs and charts, and broken songs with their reason")
    _songs_args(p)
    p = sub.add_parser("demo", help="play one chart by script (autoplay or a replay)")
    _songs_args(p)
    p.add_argument("--song", default=None, help="title or folder name (default: the first song)")
    p.add_argument("--difficulty", default=None, help="Beginner, Easy, Medium, Hard, Challenge, Edit")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--autoplay", action="store_true", help="perfect inputs made from the chart")
    src.add_argument("--replay", type=input_file, help="a replay file (.jsonl) to play back")
    p.add_argument("--force", action="store_true", help="play a replay recorded on another song, chart or simfile")
    p.add_argument("--record", type=output_file, default=None, help="record the inputs to this replay file")
    p.add_argument("--headless", action="store_true", help="offscreen, manual clock, as fast as possible")
    p.add_argument("--fps", type=Number(1.0, MAX_FPS), default=60.0,
                   help=f"frames per second of the manual clock (1 to {MAX_FPS:g})")
    p.add_argument("--size", type=Size(), default=(1280, 720), help="frame size WxH")
    p.add_argument("--frames-dir", type=output_dir, default=None, help="write PNG frames here")
    p.add_argument("--frame-every", type=Integer(1, MAX_FRAMES), default=1, help="write every K-th frame")
    p.add_argument("--report", type=output_file, default=None, help="write the JSON report here")
    _stage_choice_args(p)
    p = sub.add_parser("stages", help="list stages, their effect and model statistics")
    _stages_args(p)
    p = sub.add_parser("render", help="render one frame of a stage offscreen to a PNG")
    _stages_args(p)
    p.add_argument("--stage", required=True, help="stage name (see the stages command)")
    p.add_argument("--effect", default=None, help="override the stage's effect: phong, toon, shadow")
    p.add_argument("--shadow-size", type=Integer(256, 4096), default=None, help="shadow map size: 256 to 4096")
    p.add_argument("--filter", default=None, help="shadow filter: none, bilinear, gauss3, poisson, pcss")
    p.add_argument("--size", type=Size(), default=(1280, 720), help="image size WxH")
    p.add_argument("--time", type=Number(0.0, MAX_SONG_S), default=0.0,
                   help="song time in seconds (moves the camera)")
    p.add_argument("--out", type=output_file, required=True, help="the PNG to write")
    from game.build_assets import add_build_assets_parser

    add_build_assets_parser(sub)
    from game.tracker_commands import add_tracker_parsers

    add_tracker_parsers(sub)
    from game.autochart_command import add_autochart_parser

    add_autochart_parser(sub)
    from game.bench.command import add_bench_parser

    add_bench_parser(sub)
    from game.tour import add_tour_parser

    add_tour_parser(sub)
    return parser


def _stages_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--stages-dir", action="append", type=path_arg, default=[],
                   help="a folder of stage .toml files (repeatable); the bundled stages are always included")


def _stage_choice_args(p: argparse.ArgumentParser) -> None:
    _stages_args(p)
    which = p.add_mutually_exclusive_group()
    which.add_argument("--stage", default=None,
                       help="the stage behind the track (default: the song's own, else the default_stage setting)")
    which.add_argument("--no-stage", action="store_true", help="no 3D stage: the plain background (fastest)")


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``run_game.py`` and the ``cam2dance`` command."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    argv = list(sys.argv[1:] if argv is None else argv)
    _safe_streams()
    parser = build_parser()
    if not argv or argv[0].startswith("-") and argv[0] not in ("-h", "--help"):
        argv.insert(0, "play")
    args = parser.parse_args(argv)
    try:
        return _dispatch(args)
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading: not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def _safe_streams() -> None:
    """Printing never fails on a character the console cannot show (a name in undecodable bytes from argv or
    a file system: a lone surrogate); it is written escaped instead."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(AttributeError, ValueError, io.UnsupportedOperation):
            stream.reconfigure(errors="backslashreplace")


def _dispatch(args: argparse.Namespace) -> int:
    """Run the chosen sub-command."""
    command = args.command
    if getattr(args, "headless", False) or command in OFFSCREEN_COMMANDS:
        os.environ["SDL_VIDEODRIVER"] = "offscreen"
    if os.environ.get("SDL_VIDEODRIVER") == "offscreen":
        # SDL's offscreen driver makes EGL contexts; PyOpenGL must pick EGL before its first import.
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    module, name = HANDLERS[command]
    return getattr(importlib.import_module(module), name)(args)
