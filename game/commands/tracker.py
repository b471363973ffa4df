"""The ``calibrate`` and ``tracker-check`` commands of the stereo foot tracker.

``calibrate`` calibrates two cameras from chessboard image pairs (``left_*.png`` / ``right_*.png`` in
a folder) or from the synthetic rig's renders (``--synthetic``) and saves the calibration as JSON.
``tracker-check --synthetic`` renders the virtual dancer dancing a chart excerpt with the synthetic rig,
tracks its feet and writes a JSON report (feet error, step events against note times, tracker time per
stereo pair). Bad input prints one line naming the file and exits 2; no GL exits 1.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from game.atomic import write_text_atomic
from game.cli_args import Integer, Number, input_file, output_dir, output_file, path_arg, say
from game.messages import quoted

DEFAULT_SONG = "GearShift"
DEFAULT_DIFFICULTY = "Medium"


def add_tracker_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add ``calibrate`` and ``tracker-check`` to the command line."""
    p = subparsers.add_parser("calibrate", help="stereo-calibrate the two tracker cameras with a chessboard")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--images", type=path_arg, help="a folder of left_*.png / right_*.png chessboard pairs")
    src.add_argument("--synthetic", action="store_true", help="calibrate the synthetic rig from its renders")
    p.add_argument("--cols", type=Integer(2, 64), default=9, help="inner corners along the board's width")
    p.add_argument("--rows", type=Integer(2, 64), default=6, help="inner corners along the board's height")
    p.add_argument("--square", type=Number(0.0, 10.0, open_lo=True), default=0.04, help="square size in metres")
    p.add_argument("--out", type=output_file, default=None,
                   help="where to save the calibration (default: tracker_calibration.json in the config folder)")
    p = subparsers.add_parser("tracker-check", help="track a synthetic stereo rig and report the accuracy")
    p.add_argument("--synthetic", action="store_true", required=True, help="render the rig with our renderer")
    p.add_argument("--report", type=output_file, required=True, help="write the JSON report here")
    p.add_argument("--song", default=DEFAULT_SONG, help="bundled song folder or title")
    p.add_argument("--difficulty", default=DEFAULT_DIFFICULTY, help="chart difficulty")
    p.add_argument("--start", type=Number(0.0, 86400.0), default=4.0, help="excerpt start (song seconds)")
    p.add_argument("--duration", type=Number(0.0, 600.0, open_lo=True), default=4.0, help="excerpt length (seconds)")
    p.add_argument("--fps", type=Number(1.0, 240.0), default=60.0, help="camera frames per second")
    p.add_argument("--calibration", type=input_file, default=None, help="use this calibration instead of calibrating")
    p.add_argument("--frames-dir", type=output_dir, default=None, help="write every 30th stereo pair here as PNG")


def _calibration_path(args: argparse.Namespace) -> Path:
    if args.out is not None:
        return args.out
    from game.input.tracker.select import CALIBRATION_FILE
    from game.services import UserDirs

    return UserDirs.default().config / CALIBRATION_FILE


def cmd_calibrate(args: argparse.Namespace) -> int:
    """Calibrate and save; prints the reprojection error."""
    from game.input.tracker.rig_calibration import CalibrationError, ChessboardSpec, calibrate_stereo, load_image_pairs

    spec = ChessboardSpec(args.cols, args.rows, args.square)
    try:
        if args.synthetic:
            window = _window()
            if window is None:
                return 1
            from game.tracker_check.check import calibrate_rig
            from game.tracker_check.rig import SyntheticRig

            rig = SyntheticRig(window.ctx, chessboard=spec)
            try:
                calibration = calibrate_rig(rig)
            finally:
                rig.release()
                window.close()
        else:
            calibration = calibrate_stereo(load_image_pairs(args.images), spec)
    except CalibrationError as exc:
        say(str(exc))
        return 2
    out = _calibration_path(args)
    out.parent.mkdir(parents=True, exist_ok=True)
    calibration.save(out)
    print(f"calibrated: reprojection error {calibration.rms:.3f} px, baseline "
          f"{float((calibration.t ** 2).sum() ** 0.5) * 100:.1f} cm; saved {out}")
    return 0


def cmd_tracker_check(args: argparse.Namespace) -> int:
    """Run the synthetic check and write the report."""
    from game.chart.library import find_song, scan_songs
    from game.commands.demo import pick_chart
    from game.input.tracker.rig_calibration import CalibrationError, StereoCalibration
    from game.paths import BUNDLED_SONGS
    from game.tracker_check.check import run_check

    songs, _broken = scan_songs([BUNDLED_SONGS])
    song = find_song(songs, args.song)
    chart = pick_chart(song, args.difficulty) if song else None
    if chart is None:
        say(f"tracker-check: no bundled song {quoted(args.song, 80)} with a {quoted(args.difficulty, 40)} chart")
        return 2
    try:
        calibration = StereoCalibration.load(args.calibration) if args.calibration else None
    except CalibrationError as exc:
        say(str(exc))
        return 2
    window = _window()
    if window is None:
        return 1
    try:
        report = run_check(window.ctx, chart, args.start, args.start + args.duration, args.fps,
                           calibration=calibration, frames_dir=args.frames_dir)
    finally:
        window.close()
    report["chart"] = f"{song.name} {chart.difficulty} {args.start:g}-{args.start + args.duration:g} s"
    write_text_atomic(args.report, json.dumps(report, indent=1) + "\n")
    err = report["event_error_ms"]
    print(f"tracker-check: {report['frames']} frames, feet error {report['mean_error_cm']:.2f} cm mean "
          f"({report['max_error_cm']:.2f} max), {report['events']} presses for {report['notes']} notes, "
          f"{report['missed']} missed, {report['extra']} extra, timing {err['mean']:+.1f} ms mean "
          f"({err['max_abs']:.1f} max), {report['tracker_ms_per_pair']['mean']:.1f} ms per stereo pair")
    return 0


def _window():
    """A small offscreen window for the synthetic rig, or None (with the reason printed)."""
    from game.render.window import GLUnavailableError, Window

    try:
        return Window.create(size=(64, 64), title="cam2dance tracker", headless=True, vsync=False)
    except GLUnavailableError as exc:
        say(str(exc))
        return None


COMMANDS = {"calibrate": "cmd_calibrate", "tracker-check": "cmd_tracker_check"}
OFFSCREEN = frozenset(COMMANDS)
ORDER = 40
register = add_tracker_parsers
