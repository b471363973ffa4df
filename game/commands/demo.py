"""The ``demo`` command: one chart played by script (autoplay or a replay), optionally headless.

Headless demos run offscreen on a manual clock that advances by exact frame steps,
as fast as the machine allows, and write PNG frames and a JSON report. The song's stage (or ``--stage``)
is drawn behind the track; the report names it with the passes of its last frame.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from game.chart.song import Chart, Song
from game.cli_args import say
from game.commands.play import display_problem, load_services, stage_choice
from game.messages import quoted
from game.names import printable


def pick_chart(song: Song, difficulty: str | None) -> Chart | None:
    """The chart of that difficulty (case-insensitive), or the song's first chart."""
    if difficulty is None:
        return song.charts[0] if song.charts else None
    for chart in song.charts:
        if chart.difficulty.lower() == difficulty.lower():
            return chart
    return None


def _save_frame(app: Any, index: int, frames_dir: Path, every: int) -> None:
    """Write frame ``index`` as a PNG when it falls on the ``every`` grid."""
    if index % every:
        return
    from PIL import Image

    Image.fromarray(app.window.read_rgb()).save(frames_dir / f"frame_{index:06d}.png")


def judged_as_recorded(settings: Any, played: dict[str, Any], path: Path) -> Any:
    """``settings`` with the judge preset and scale a replay was played with (bad values: a warning)."""
    import dataclasses

    from game.config import validated

    preset, scale = played.get("judge_preset", settings.judge_preset), played.get("judge_scale", 1.0)
    try:
        return dataclasses.replace(settings, judge_preset=validated("judge_preset", preset),
                                   judge_scale=validated("judge_scale", scale))
    except ValueError:
        print(f"{printable(path)}: replay header has judge settings {preset!r:.40}/{scale!r:.40}; "
              f"judging with the defaults")
        return settings


def cmd_demo(args: argparse.Namespace) -> int:
    """Play one chart by script; print a summary and write the report. Exit 2 on bad input."""
    from game.chart.library import find_song
    from game.chart.loader import SongLoadError
    from game.config import Settings
    from game.input.autoplay import AutoplaySource
    from game.input.replay import ReplayError, ReplayHeader, ReplayRecorder, ReplaySource, load_replay, mismatch

    problem = None if args.headless else display_problem(False)  # headless: checked as its frame is made
    if problem is not None:
        say(problem)
        return 1
    services = load_services(args)
    services.settings = Settings()  # scripted plays are reproducible: they never use personal settings
    if not services.songs:
        say("demo: no playable songs found")
        return 2
    replay = None
    if args.replay is not None:
        try:
            replay = load_replay(args.replay)
        except ReplayError as exc:
            say(f"demo: {printable(exc)}")
            return 2
    wanted = args.song or (replay.header.song if replay else None)  # a replay names its song and chart
    song = find_song(services.songs, wanted) if wanted else services.songs[0]
    if song is None:
        say(f"demo: no song matches {quoted(printable(wanted), 80)}")
        return 2
    difficulty = args.difficulty or (replay.header.difficulty if replay else None)
    song = _among_packs(services.songs, song, wanted, replay, difficulty)
    chart = pick_chart(song, difficulty)
    if chart is None:
        names = ", ".join(c.difficulty for c in song.charts)
        say(f"demo: {quoted(song.title, 80)} has no {quoted(printable(difficulty), 40)} chart (it has: {names})")
        return 2
    try:
        chart.load()  # a listed chart reads its notes now
    except SongLoadError as exc:
        say(f"demo: {exc}")
        return 2
    if replay is not None:
        differs = mismatch(replay.header, song, chart)
        if differs is not None and not getattr(args, "force", False):
            say(f"demo: {printable(args.replay)}: recorded on {differs}; not played (--force plays it anyway)")
            return 2
        if differs is not None:
            print(f"demo: {printable(args.replay)}: recorded on {differs}; playing it anyway (--force)")
        source = ReplaySource(replay.events)
        services.settings = judged_as_recorded(services.settings, replay.header.settings, args.replay)
    else:
        source = AutoplaySource(chart.notes)
    recorder = ReplayRecorder(ReplayHeader.for_chart(song, chart)) if args.record else None
    report = run_play(args, services, song, chart, source, recorder)
    if report is None:
        return 1
    failed = _save_outputs(args, recorder, report)
    j = report["judgments"]
    print(f"{song.title} [{chart.difficulty} {chart.meter}]: {report['score_percent']:.2f}% {report['grade']}, "
          f"W1 {j['W1']} W2 {j['W2']} W3 {j['W3']} Miss {j['Miss']}, "
          f"max |error| {report['timing_error_ms']['max_abs']:.3f} ms, "
          f"{report['frames']} frames in {report['wall_s']:.1f} s, {_stage_text(report['stage'])}")
    return 1 if failed else 0


def _among_packs(songs: list[Song], song: Song, wanted: str | None, replay: Any, difficulty: str | None) -> Song:
    """``song``, or the song of its name in another pack that a replay was recorded on; a bare name that
    several packs hold is said in one line (``pack/song`` picks one)."""
    from game.chart.library import same_name
    from game.input.replay import mismatch

    twins = same_name(songs, song)
    if len(twins) < 2 or (wanted and "/" in wanted.replace("\\", "/")):
        return song
    if replay is not None:
        for twin in twins:
            chart = pick_chart(twin, difficulty)
            if chart is not None and mismatch(replay.header, twin, chart) is None:
                return twin
    packs = ", ".join(printable(t.folder.parent.name) for t in twins)
    print(f"demo: {quoted(song.display_name, 80)} is in packs {packs}; playing "
          f"{printable(song.folder.parent.name)}/{song.display_name} (name another as pack/song)")
    return song


def _save_outputs(args: argparse.Namespace, recorder: Any, report: dict[str, Any]) -> bool:
    """Write the replay and the report; a file that cannot be written after all (its folder went away during
    the play) is one line each, and True."""
    from game.atomic import write_text_atomic

    failed = False
    writes = [(args.record, "replay", lambda: recorder.save(args.record))] if recorder is not None else []
    if args.report is not None:
        writes.append((args.report, "report",
                       lambda: write_text_atomic(args.report, json.dumps(report, indent=2) + "\n")))
    for path, what, write in writes:
        try:
            write()
        except OSError as exc:
            say(f"{path}: cannot write the {what} ({exc.strerror or exc})")
            failed = True
    return failed


def _stage_text(stage: dict | None) -> str:
    return f"stage {stage['name']} ({stage['effect']})" if stage else "no stage"


def run_play(args: argparse.Namespace, services: Any, song: Song, chart: Chart, source: Any,
             recorder: Any) -> dict[str, Any] | None:
    """Run the gameplay screen to the end of the chart and return the report."""
    from game.app import App
    from game.clock import FrameSongClock, ManualClock, WallClock
    from game.dancer import dancer_report
    from game.plays import build_play
    from game.render.window import GLUnavailableError, Window
    from game.screens.gameplay import GameplayScreen

    try:
        window = Window.create(size=args.size, title="Cam2Dance demo", headless=args.headless, vsync=False)
    except GLUnavailableError as exc:
        say(str(exc))
        return None
    hook = None
    if args.frames_dir is not None:
        try:
            args.frames_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            say(f"{args.frames_dir}: cannot make the frames folder ({exc.strerror or exc})")
            window.close()
            return None
        every = max(1, args.frame_every)

        def hook(app: Any, index: int) -> None:
            _save_frame(app, index, args.frames_dir, every)

    music = None
    if args.headless:
        manual = ManualClock(args.fps)
        app = App(window=window, clock=manual, services=services, step=manual.step, frame_hook=hook)
        clock = FrameSongClock(manual)
    else:
        from game.audio.music import MusicPlayer

        music = services.music = MusicPlayer.open()
        if music.available and song.music_path is not None:
            try:
                music.load(song.music_path)
            except Exception as exc:  # noqa: BLE001 - any decoder error: the demo plays on silent, say why
                from game.screens.stage_choice import first_line

                services.warn(f"{song.music_path}: cannot play the music ({first_line(exc)}); playing silent")
        app = App(window=window, clock=WallClock(), services=services, frame_hook=hook, live=True)
        clock = services.song_clock(music.for_song(song.music_path), services.settings.audio_offset_ms)
    stages = stage_choice(args, services)
    setup = build_play(song, chart, services.settings, clock, [source], recorder=recorder,
                       stage=stages.name_for(song), stage_dirs=stages.dirs)
    reports: list[dict] = []

    def finished(result: list[dict]) -> None:
        reports.extend(result)
        app.quit()

    started = time.perf_counter()
    screen = GameplayScreen(setup, finished)
    app.push(screen)
    try:
        app.run()
    finally:
        app.release()
        if music is not None:
            music.close()
        window.close()
    if not reports:
        return None
    return {
        "song": song.title,
        "chart": {"difficulty": chart.difficulty, "meter": chart.meter, "notes": chart.notes.judged_count()},
        **reports[0],
        "stage": screen.stage_info,
        "dancer": dancer_report(chart),
        "frames": app.frames,
        "wall_s": round(time.perf_counter() - started, 3),
    }


COMMANDS = {"demo": "cmd_demo"}
ORDER = 10
MAX_FPS = 1000.0  # frames per second of a headless demo's clock
MAX_FRAMES = 10**9


def register(sub: argparse._SubParsersAction) -> None:
    """The ``demo`` sub-command."""
    from game.cli_args import Integer, Number, Size, input_file, output_dir, output_file, songs_args, stage_choice_args

    p = sub.add_parser("demo", help="play one chart by script (autoplay or a replay)")
    songs_args(p)
    p.add_argument("--song", default=None,
                   help="title or folder name, or pack/song (as the songs command lists them; default: the first song)")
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
    stage_choice_args(p)
