"""``autochart``: turn music files into StepMania song folders the game lists at once.

Each song's lines say how sure the beat analysis is (a chart is written however unsure) and each
difficulty's meter and density. Exit codes: 0 every file charted; 1 some files could not be charted (one
line each on stderr, naming the file); 2 bad arguments (an unknown difficulty).
"""

from __future__ import annotations

import argparse
import sys
from typing import TextIO

from game.cli_args import Integer, output_dir, path_arg
from game.messages import quoted
from game.paths import AUTOCHART_SONGS
from game.progress_text import bar_text

__all__ = ["DEFAULT_OUT", "add_autochart_parser", "cmd_autochart"]

HOPS = (64, 128, 256, 512, 1024)
DEFAULT_OUT = AUTOCHART_SONGS


def add_autochart_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``autochart`` sub-command to ``subparsers``."""
    p = subparsers.add_parser("autochart", help="make step charts for music files (OGG, MP3, WAV, FLAC)")
    p.add_argument("audio", nargs="+", type=path_arg, help="music files to chart")
    p.add_argument("--out", type=output_dir, default=DEFAULT_OUT,
                   help=f"songs folder to write into (default {DEFAULT_OUT})")
    p.add_argument("--difficulties", nargs="+", default=None,
                   help="Beginner Easy Medium Hard Challenge (default: all five)")
    p.add_argument("--hop", type=Integer(64, 1024), choices=HOPS, default=256, metavar="HOP",
                   help="onset-envelope hop at 22050 Hz: 64, 128, 256, 512 or 1024 (default 256)")
    return p


def _bar(out: TextIO, index: int, total: int, name: str, done: float, what: str) -> None:
    out.write(f"\r[{index}/{total}] {name[:32]:<32} {bar_text(done)} {what:<16}")
    out.flush()


def cmd_autochart(args: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """Chart every file in ``args.audio`` into ``args.out``; see the module docstring for exit codes."""
    from game.audio.beats import BeatSettings
    from game.audio.decode import AudioError
    from game.chart.autochart import LEVELS
    from game.chart.autochart_song import chart_file, confidence_lines, failure_message

    out = out or sys.stdout
    err = err or sys.stderr
    names = {lv.name.lower(): lv.name for lv in LEVELS}
    wanted = None
    if args.difficulties:
        bad = [d for d in args.difficulties if d.lower() not in names]
        if bad:
            err.write(f"autochart: unknown difficulty {quoted(bad[0])}; choose from {', '.join(names.values())}\n")
            return 2
        wanted = tuple(names[d.lower()] for d in args.difficulties)
    if getattr(args, "hop", 256) not in HOPS:
        err.write(f"autochart: --hop must be one of 64, 128, 256, 512, 1024, not {args.hop}\n")
        return 2
    settings = BeatSettings(hop=getattr(args, "hop", 256))
    failed = 0
    total = len(args.audio)
    for i, path in enumerate(args.audio, 1):
        try:
            result = chart_file(path, args.out, wanted, settings,
                                progress=lambda done, what, i=i, path=path: _bar(out, i, total, path.name, done, what))
        except (AudioError, OSError) as exc:  # bad audio; an output folder that cannot be written
            out.write("\n")
            err.write(failure_message(path, exc) + "\n")
            failed += 1
            continue
        out.write(f"\n  wrote {result.ssc}\n")
        byline = f" by {result.tags.artist}" if result.tags.artist else ""
        out.write(f"  {result.title}{byline}: {result.audio_seconds:.0f} s of audio in {result.seconds:.1f} s\n")
        out.writelines(f"  {line}\n" for line in confidence_lines(result.grid))
        out.write("  " + ", ".join(f"{c.difficulty} {c.meter} ({c.nps:.1f} notes/s)" for c in result.charts) + "\n")
    return 1 if failed else 0


COMMANDS = {"autochart": "cmd_autochart"}
ORDER = 50
register = add_autochart_parser
