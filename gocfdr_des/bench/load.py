"""The machine's load, printed beside each benchmark figure (the machines these figures come
from are shared, so a figure means little without the load it ran under): the load average,
and the share of the cores' time spent busy while a measurement ran."""

from __future__ import annotations

import os
from pathlib import Path

PROC_STAT = Path("/proc/stat")


def load_average() -> str:
    """``load average 1 min 5 min 15 min`` (``n/a`` where the system has none)."""
    try:
        return "load average {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:  # not available on this system
        return "load average n/a"


def cpu_times() -> tuple[int, int] | None:
    """(busy, total) clock ticks of all cores since boot, from Linux's ``/proc/stat``
    (busy: every column but idle and iowait); ``None`` where there is no such file."""
    try:
        first = PROC_STAT.read_text().split("\n", 1)[0].split()
    except OSError:
        return None
    if not first or first[0] != "cpu":
        return None
    ticks = [int(value) for value in first[1:9]]  # user nice system idle iowait irq softirq steal
    total = sum(ticks)
    return total - ticks[3] - ticks[4], total


def busy_share(before: tuple[int, int] | None, after: tuple[int, int] | None) -> float | None:
    """Share of the cores' time spent busy between two :func:`cpu_times` (None: unknown)."""
    if before is None or after is None or after[1] <= before[1]:
        return None
    return (after[0] - before[0]) / (after[1] - before[1])
