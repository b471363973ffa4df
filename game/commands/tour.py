"""The ``tour`` command: walk through every screen headless, write PNGs and tour.json (``game.tour``)."""

from __future__ import annotations

import argparse
import os

from game.cli_args import Integer, Number, Size, output_dir, path_arg, songs_args, stages_args
from game.tour.record import DEFAULT_SIZE, safe_text

COMMANDS = {"tour": "cmd_tour"}
OFFSCREEN = frozenset(COMMANDS)
ORDER = 80


def cmd_tour(args: argparse.Namespace) -> int:
    """Run the tour; print one line per leg and the outcome. Exit 0 only when nothing crashed."""
    os.environ["SDL_AUDIODRIVER"] = "dummy"  # the tour is never heard
    try:  # before anything runs: a report that cannot be written must not be found out at the end
        args.out.mkdir(parents=True, exist_ok=True)
        probe = args.out / f".tour-{os.getpid()}.tmp"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        print(f"tour: --out {safe_text(str(args.out))}: cannot write there ({exc.strerror or exc})")
        return 2
    from game.tour.runner import run_tour

    record, report = run_tour(args)
    for leg in record.legs:
        error = leg["error"]
        state = "ok" if error is None else f"{error['kind'].upper()} at {error['screen']}: {error['type']}: " \
                                          f"{error['message'][:300]}"
        print(f"tour: leg {leg['name']}: {leg['frames']} frames in {leg.get('wall_s', 0):.1f} s, "
              f"{' > '.join(leg['screens'])}: {state}")
        if error is not None and error["kind"] == "crash":
            print("\n".join(f"    {line}" for line in error["traceback"]))
    for bad in record.bad_frames[:5]:
        print(f"tour: bad frame {bad['frame']} ({bad['leg']}, {bad['screen']}): {', '.join(bad['problems'])}")
    if report.get("gl_leaks"):
        print(f"tour: {len(report['gl_leaks'])} GL objects still alive at close")
    print(f"tour: {len(report['screens_reached'])} screens reached ({', '.join(report['screens_reached'])}), "
          f"{record.frames} frames, {len(record.bad_frames)} bad, {len(record.pngs)} PNGs, "
          f"{report['wall_s']:.1f} s; report {args.out / 'tour.json'}")
    return 0 if record.ok else 1


def register(sub: argparse._SubParsersAction) -> None:
    """The ``tour`` sub-command."""
    p = sub.add_parser("tour", help="walk through every screen headless; PNGs and a JSON report")
    songs_args(p)
    p.add_argument("--out", type=output_dir, required=True, help="folder for the PNGs and tour.json")
    p.add_argument("--size", type=Size(), default=DEFAULT_SIZE, help="frame size WxH (default 640x360)")
    p.add_argument("--jpeg", action="store_true", help="frames as JPEG, not PNG (a gallery small enough to commit)")
    p.add_argument("--user-dir", type=path_arg, default=None,
                   help="the settings and scores the tour uses: <dir>/config, <dir>/data (default <out>/user)")
    p.add_argument("--fps", type=Number(1.0, 240.0), default=30.0, help="frames per second of the manual clock")
    p.add_argument("--every", type=Integer(0, 10**6), default=0,
                   help="also write every N-th frame (0: one PNG per visit)")
    p.add_argument("--play-s", type=Number(0.0, 600.0), default=3.0,
                   help="seconds of each scripted play before it moves on")
    stages_args(p)
