"""Measured recovery-motion durations (``t_exe``, paper Sec. III-E) as the FDR scenarios read
them: an index of empirical sample files, one per (task, fault type, framework).

The co-simulation measures every recovery motion it executes in physics and writes one file
of durations per key (:mod:`gocfdr_des.studies.cosim.motions`); ``gocfdr cosim
export-motions`` copies them next to the FDR scenarios (``scenarios/paper/fdr/motions/``).
``fdr.recovery_motions`` names the index; for a key it lists, ``t_exe`` is resampled from
the measured durations (:class:`gocfdr_des.dists.Empirical`), for any other key the task's
``recovery_execution`` (a stated assumption) stays in force.

Index columns (:data:`INDEX_COLUMNS`): ``task, fault, level, framework, file, n, mean_s,
std_s, source``; ``file`` is relative to the index, ``source`` names the co-simulation
report that measured it.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

__all__ = [
    "INDEX_COLUMNS",
    "INDEX_NAME",
    "MotionEntry",
    "motion_file_name",
    "read_motion_index",
]

INDEX_NAME = "index.csv"
"""The index file of a motion-durations folder."""
INDEX_COLUMNS: tuple[str, ...] = (
    "task",
    "fault",
    "level",
    "framework",
    "file",
    "n",
    "mean_s",
    "std_s",
    "source",
)


def motion_file_name(task: str, fault: str, framework: str) -> str:
    """``<task>__<fault>__<framework>.csv``."""
    return f"{task}__{fault}__{framework}.csv"


@dataclass(frozen=True)
class MotionEntry:
    """One indexed file: the key, the absolute path, the sample count and its source."""

    task: str
    fault: str
    framework: str
    path: Path
    n: int
    source: str


@lru_cache(maxsize=32)
def read_motion_index(path: str) -> dict[tuple[str, str, str], MotionEntry]:
    """The entries of an index, keyed by (task, fault, framework).

    Raises ``ValueError`` naming the index (and the line and the rule) for a missing index,
    a missing column, a duplicate key or a listed file that does not exist.
    """
    index = Path(path)
    if not index.is_file():
        raise ValueError(f"index {path!r} not found (write it with gocfdr cosim export-motions)")
    with index.open(encoding="utf-8", newline="") as handle:
        reader = csv.DictReader(handle)
        missing = [c for c in INDEX_COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"{index}: missing columns {missing} (need {list(INDEX_COLUMNS)})")
        entries: dict[tuple[str, str, str], MotionEntry] = {}
        for line, row in enumerate(reader, start=2):
            key = (row["task"], row["fault"], row["framework"])
            if key in entries:
                raise ValueError(f"{index}: line {line}: {key} is listed twice")
            file = (index.parent / row["file"]).resolve()
            if not file.is_file():
                raise ValueError(f"{index}: line {line}: samples file {row['file']!r} not found")
            entries[key] = MotionEntry(*key, file, int(row["n"]), row["source"])
    return entries
