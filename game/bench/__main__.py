"""``python -m game.bench [--quick] [--gpu-timers] --out DIR``: the bench command without the game's CLI."""

import argparse
import sys

from game.bench.command import add_bench_parser


def main(argv: list[str] | None = None) -> int:
    """Parse the bench arguments and run it."""
    parser = argparse.ArgumentParser(prog="python -m game.bench")
    sub = parser.add_subparsers(dest="command")
    add_bench_parser(sub)
    args = parser.parse_args(["bench", *(sys.argv[1:] if argv is None else argv)])
    return args.handler(args)


if __name__ == "__main__":
    raise SystemExit(main())
