"""Reading songs in worker processes: the parent's side (``read_in_workers``) and the worker (``python -m
game.chart.scan_worker``).

The worker: each line on stdin is a JSON list of ``[folder, names]`` jobs, answered by one line on stdout, the JSON
list of their ``[stamp, record]`` (``game.chart.song_records.read_folder``). It ends when stdin closes.

A plain child process rather than ``multiprocessing``: it starts the same from any thread of any program (the
spawn method would run the program's main module again, fork copies a process whose other threads may hold
locks)."""

from __future__ import annotations

import contextlib
import json
import os
import selectors
import subprocess
import sys
from collections import deque
from collections.abc import Iterator
from pathlib import Path

from game.chart.song_records import read_folder
from game.chart.song_walk import Found

__all__ = ["CHUNK", "idle_cores", "read_in_workers"]

CHUNK = 24  # songs a worker reads per task


def idle_cores() -> int:
    """The cores not busy now (the count less the last minute's load average, rounded; at least 1): on a machine
    other programs keep busy, worker processes only take turns with them, so songs are read here."""
    cores = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except (OSError, AttributeError):
        load = 0.0
    return max(1, min(cores, int(cores - load + 0.5)))


def read_in_workers(misses: list[Found], count: int) -> Iterator[list[tuple[Found, tuple[list, dict]]]]:
    """``read_folder`` of every song in ``count`` worker processes (``game.chart.scan_worker``), a chunk at a
    time each; a chunk whose worker died (killed, out of memory) is read here."""
    chunks = deque(misses[i:i + CHUNK] for i in range(0, len(misses), CHUNK))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(Path(__file__).resolve().parents[2]), *filter(None, [os.environ.get("PYTHONPATH")])])}
    procs = [subprocess.Popen([sys.executable, "-m", "game.chart.scan_worker"], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True, env=env)
             for _ in range(min(count, len(chunks)))]
    busy: dict[subprocess.Popen, list[Found]] = {}
    selector = selectors.DefaultSelector()

    def send(proc: subprocess.Popen) -> None:
        chunk = chunks.popleft()
        busy[proc] = chunk
        with contextlib.suppress(OSError):  # a worker that is gone answers nothing, read below
            proc.stdin.write(json.dumps([[i.path, list(i.names or ())] for i in chunk]) + "\n")
            proc.stdin.flush()

    try:
        for proc in procs:
            selector.register(proc.stdout, selectors.EVENT_READ, proc)
            send(proc)
        while busy:
            for key, _ in selector.select():
                proc = key.data
                chunk = busy.pop(proc)
                try:
                    read = [(list(files), dict(record)) for files, record in json.loads(proc.stdout.readline())]
                    if len(read) != len(chunk):
                        raise ValueError("an answer of another length")
                    alive = True
                except (TypeError, ValueError):  # the worker died, or said something else: no more work for it
                    selector.unregister(proc.stdout)
                    read, alive = [read_folder(i.path, i.names or ()) for i in chunk], False
                yield list(zip(chunk, read, strict=True))
                if chunks and alive:
                    send(proc)
            if not busy:  # every worker left with work still to do: the rest here
                while chunks:
                    chunk = chunks.popleft()
                    yield [(i, read_folder(i.path, i.names or ())) for i in chunk]
    finally:
        selector.close()
        for proc in procs:
            with contextlib.suppress(OSError):
                proc.stdin.close()
        for proc in procs:
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            proc.stdout.close()


def main() -> int:
    for line in sys.stdin:
        jobs = json.loads(line)
        done = [read_folder(str(folder), tuple(names)) for folder, names in jobs]
        sys.stdout.write(json.dumps(done) + "\n")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
