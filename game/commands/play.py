"""The ``songs`` and ``play``/``solo`` commands, and the set-up they share."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import TYPE_CHECKING

from game.cli_args import say
from game.names import printable
from game.paths import BUNDLED_SONGS
from game.services import Services, UserDirs

if TYPE_CHECKING:
    from game.screens.stage_choice import StageChoice


def songs_dirs(extra: list[Path]) -> list[Path]:
    """The bundled songs first, then every ``--songs-dir`` given."""
    return [BUNDLED_SONGS, *extra]


def load_services(args: argparse.Namespace, dirs: UserDirs | None = None, background: bool = False) -> Services:
    """Read settings and scan songs (``background``: in a thread, the song list filling as the game runs);
    problems become warnings, never tracebacks."""
    from game.atomic import clean_stale_temps
    from game.config import load_settings

    dirs = dirs or UserDirs.default()
    clean_stale_temps(dirs.config)  # what killed saves of the settings left (scores: ScoreBook.load)
    settings, warnings = load_settings(dirs.settings_file)
    services = Services(settings=settings, dirs=dirs)
    for w in warnings:
        services.warn(w)
    for d in args.songs_dir:
        if not d.is_dir():
            services.warn(f"{d}: songs folder not found")
    services.load_songs(songs_dirs(args.songs_dir), background=background)
    return services


def stage_choice(args: argparse.Namespace, services: Services) -> StageChoice:
    """The stage folders, the default stage and ``--stage``/``--no-stage``; each broken stage is a warning."""
    from game.screens.stage_choice import StageChoice, stage_dirs

    choice = StageChoice(dirs=stage_dirs(getattr(args, "stages_dir", None) or []),
                         default=services.settings.default_stage, override=getattr(args, "stage", None),
                         off=bool(getattr(args, "no_stage", False)))
    for problem in choice.problems():
        services.warn(problem)
    return choice


def _length(seconds: float) -> str:
    return f"{int(seconds) // 60}:{int(seconds) % 60:02d}"


def _bpm(lo: float, hi: float) -> str:
    return f"{lo:g}" if abs(hi - lo) < 1e-6 else f"{lo:g}-{hi:g}"


def cmd_songs(args: argparse.Namespace) -> int:
    """List every song and chart, and every broken song with its reason. Exit 0 even with broken songs."""
    services = load_services(args)
    charts = 0
    for song in services.songs:
        stage = f", stage {song.stage}" if song.stage else ""
        print(f"{printable(song.folder.parent.name)}/{song.display_name}: \"{song.title}\" by "
              f"{song.artist or 'unknown'}, "
              f"BPM {_bpm(*song.bpm_range)}, {_length(song.length_s)}{stage}")
        for chart in song.charts:
            charts += 1
            extra = f"  [unsupported: {', '.join(chart.unsupported)}]" if chart.unsupported else ""
            print(f"    {chart.difficulty:<10} {chart.meter:>2}  {chart.counts.notes} notes{extra}")
        for warning in song.warnings:
            print(f"    warning: {warning}")
    for broken in services.broken:
        print(f"BROKEN {printable(broken.folder)}: {broken.reason}")
    print(f"{len(services.songs)} songs, {charts} charts, {len(services.broken)} broken")
    return 0


def cmd_solo(args: argparse.Namespace) -> int:
    """``solo``: the game with the keyboard standing in for the cameras."""
    return cmd_play(args, solo=True)


def display_problem(headless: bool) -> str | None:
    """Why no game window (or offscreen frame) can be made here, in one line, or None: checked before anything
    else runs or imports OpenGL (``game.render.display``), so that line is all the player sees."""
    from game.render.display import check_display
    from game.render.errors import GLUnavailableError

    try:
        check_display(headless)
    except GLUnavailableError as exc:
        return str(exc)
    return None


def cmd_play(args: argparse.Namespace, solo: bool = False) -> int:
    """Open the game window (or an offscreen one) at the title screen."""
    headless = args.headless or os.environ.get("SDL_VIDEODRIVER") == "offscreen"
    problem = display_problem(headless)
    if problem is not None:
        say(problem)
        return 1
    from game.app import App
    from game.audio.music import MusicPlayer, apply_volume
    from game.clock import WallClock
    from game.render.window import GLUnavailableError, Window
    from game.screens.title import TitleScreen

    services = load_services(args, background=True)  # the title screen is up while the songs are read
    if not solo:
        from game.input.tracker.stereo import probe_cameras

        services.cameras = probe_cameras()
        if not services.cameras:
            services.warn("no stereo cameras found: playing with the keyboard simulation (solo)")
    size = args.size or (services.settings.width, services.settings.height)
    try:
        window = Window.create(size=size, title="Cam2Dance", headless=headless,
                               vsync=services.settings.vsync, fullscreen=services.settings.fullscreen)
    except GLUnavailableError as exc:
        say(str(exc))
        return 1
    services.music = MusicPlayer.open()
    if not services.music.available:
        services.warn(services.music.message)
    apply_volume(services.music, services.settings.volume)
    app = App(window=window, clock=WallClock(), services=services, live=not headless)
    choice = stage_choice(args, services)
    app.show_notes(services.messages)  # a settings file kept aside is said on screen before anything is saved
    app.push(TitleScreen(choice))
    max_frames = args.max_frames
    if headless and max_frames is None:
        max_frames = 120
        print("Offscreen video (no display): showing the title screen for 120 frames, then quitting.")
    try:
        app.run(max_frames=max_frames)
    finally:
        services.stop_scan()
        app.release()
        services.music.close()
        window.close()
    print("screens visited: " + " > ".join(app.log))
    return 0


COMMANDS = {"play": "cmd_play", "solo": "cmd_solo", "songs": "cmd_songs"}
ORDER = 0  # first in the help
MAX_FRAMES = 10**9


def register(sub: argparse._SubParsersAction) -> None:
    """The ``play``, ``solo`` and ``songs`` sub-commands."""
    from game.cli_args import Integer, Size, songs_args, stage_choice_args

    for name, text in (("play", "play in a window (default)"), ("solo", "play with the keyboard, no cameras")):
        p = sub.add_parser(name, help=text)
        songs_args(p)
        p.add_argument("--size", type=Size(), default=None, help="window size WxH")
        p.add_argument("--headless", action="store_true", help="render offscreen (no window)")
        p.add_argument("--max-frames", type=Integer(0, MAX_FRAMES), default=None,
                       help="quit after N frames (for checks)")
        stage_choice_args(p)
    songs_args(sub.add_parser("songs", help="list songs and charts, and broken songs with their reason"))
