"""A song-reading worker process (``python -m game.chart.scan_worker``): each line on stdin is a JSON list of
``[folder, names]`` jobs, answered by one line on stdout, the JSON list of their ``[stamp, record]``
(``game.chart.library.read_folder``). It ends when stdin closes.

A plain child process rather than ``multiprocessing``: it starts the same from any thread of any program (the
spawn method would run the program's main module again, fork copies a process whose other threads may hold
locks)."""

from __future__ import annotations

import json
import os
import sys


def main() -> int:
    from game.chart.library import read_folder

    if hasattr(os, "nice"):
        os.nice(0)

    for line in sys.stdin:
        jobs = json.loads(line)
        done = [read_folder(str(folder), tuple(names)) for folder, names in jobs]
        sys.stdout.write(json.dumps(done) + "\n")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
