"""``python -m game.bench [--quick] [--gpu-timers] --out DIR``: the bench command without the game's CLI."""

import argparse
import sys

from game.bench.command import add_bench_parser
from game.cli_args import Parser


def build_parser() -> argparse.ArgumentParser:
    """The bench command's parser, on its own."""
    parser = Parser(prog="python -m game.bench")
    add_bench_parser(parser.add_subparsers(dest="command"))
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse the bench arguments and run it."""
    args = build_parser().parse_args(["bench", *(sys.argv[1:] if argv is None else argv)])
    return args.handler(args)


if __name__ == "__main__":
    raise SystemExit(main())
