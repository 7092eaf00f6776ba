"""Helpers for the process-control tests: is a process gone?"""

from __future__ import annotations

import os
import time
from pathlib import Path


def dead(pid: int) -> bool:
    """Gone, or a zombie (dead, only not reaped by its parent)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    status = Path(f"/proc/{pid}/status")
    return status.exists() and "State:\tZ" in status.read_text()


def wait_dead(*pids: int, within: float = 5.0) -> bool:
    """True once every one of ``pids`` is dead, False if some is still alive after ``within`` seconds."""
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        if all(dead(p) for p in pids):
            return True
        time.sleep(0.05)
    return all(dead(p) for p in pids)
