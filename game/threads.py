"""Threads that stand in for devices: asking the OS to run them ahead of ordinary work."""

from __future__ import annotations

import os
import threading

NICE = -10
FIFO_PRIORITY = 1  # the lowest real-time priority: above every ordinary thread, below the system's own


def raise_priority() -> str:
    """Ask the OS to run the calling thread ahead of ordinary work, as StepMania's input threads are: a
    real-time (FIFO) thread where allowed, else a lower nice value (Linux: root or CAP_SYS_NICE). The thread
    must sleep between its bits of work. Returns what was granted: "fifo", "nice" or "none"."""
    tid = threading.get_native_id()
    try:
        os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(FIFO_PRIORITY))
        return "fifo"
    except (OSError, AttributeError):
        pass
    try:
        os.setpriority(os.PRIO_PROCESS, tid, NICE)
        return "nice"
    except (OSError, AttributeError):
        return "none"
