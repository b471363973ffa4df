"""Cam2Dance entry point: parses the command line through game.cli."""

import sys

from game.cli import main

if __name__ == "__main__":
    sys.exit(main())
