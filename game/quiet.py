"""Keep what C libraries print while one call runs (ALSA's "cannot find card", libwayland's XDG_RUNTIME_DIR
line, SDL's and Mesa's warnings) off the console: the process's stderr (file descriptor 2) goes to a
temporary file for the call, and the lines come back to the caller, who says what matters in one line."""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import tempfile
from collections.abc import Iterator

__all__ = ["c_stderr_kept"]

log = logging.getLogger(__name__)
STDERR_FD = 2


@contextlib.contextmanager
def c_stderr_kept(what: str) -> Iterator[list[str]]:
    """Inside the block, whatever is written to file descriptor 2 lands in a temporary file; the list yielded
    holds its lines afterwards (also logged at debug level, under ``what``). Python's own ``sys.stderr`` is
    flushed first, so nothing of ours is caught. Without a descriptor 2 or a temporary folder, nothing is
    redirected."""
    lines: list[str] = []
    with contextlib.suppress(AttributeError, ValueError, OSError):
        sys.stderr.flush()
    with contextlib.ExitStack() as stack:
        try:
            saved = os.dup(STDERR_FD)
            stack.callback(os.close, saved)
            sink = stack.enter_context(tempfile.TemporaryFile())  # a regular file of our own, never a device
        except OSError:
            sink = None
        if sink is None:  # no descriptor 2 or no temporary folder: nothing is redirected
            yield lines
            return
        os.dup2(sink.fileno(), STDERR_FD)
        try:
            yield lines
        finally:
            os.dup2(saved, STDERR_FD)
            sink.seek(0)
            lines.extend(line for line in sink.read().decode(errors="replace").splitlines() if line.strip())
    for line in lines:
        log.debug("%s: %s", what, line)
