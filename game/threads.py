"""Threads that stand in for devices: asking the OS to run them ahead of ordinary work."""

from __future__ import annotations

import os
import threading


def raise_priority(nice: int = -10) -> bool:
    """Ask the OS to run the calling thread ahead of ordinary work, as StepMania's input threads are (Linux:
    a thread's own nice value; allowed for root or with CAP_SYS_NICE). False where it is not allowed."""
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), nice)
    except (OSError, AttributeError):
        return False
    return True
