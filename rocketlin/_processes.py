"""What this process may fork onto: its cores and whether it can fork (one rule for the figure
workers, the flight-grid axes and the dispersion executors)."""

from __future__ import annotations

import multiprocessing
import os
import sys

__all__ = ["available_cores", "can_fork"]


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def can_fork() -> bool:
    """Whether worker processes can be forked from this one (Linux with the ``fork`` start
    method; not Windows, nor macOS, whose default is ``spawn``)."""
    return sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()
