"""Top-level, picklable point functions for the sweep executor tests.

Worker processes (forkserver/spawn) and Dask workers import these by module name, which
works because pytest puts ``tests/`` on ``sys.path`` and child processes inherit it.
Run as ``python -m sweep_fixtures STORE N SLEEP LOG`` it performs a serial sweep into a
store, which the kill test interrupts with SIGKILL.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from gocfdr_des.results.point_store import PointStore
from gocfdr_des.studies.executors import Task, run_tasks


def make_tasks(
    n: int, *, sleep: float = 0.0, log: str | Path | None = None, fail_at: int | None = None
) -> list[Task]:
    """``n`` tasks with distinct seeds and row counts; ``fail_at`` makes one task raise."""
    return [
        Task(
            index=i,
            key=f"p{i:03d}",
            payload={
                "index": i,
                "seed": 1000 + i,
                "rows": 3 + i % 4,
                "sleep": sleep,
                "log": None if log is None else str(log),
                "fail": i == fail_at,
            },
        )
        for i in range(n)
    ]


def make_frame(payload: dict[str, Any]) -> pd.DataFrame:
    """A frame fully determined by the payload's seed; optionally sleeps, logs or fails."""
    if payload.get("log"):
        with open(payload["log"], "a", encoding="utf-8") as handle:
            handle.write(f"{payload['index']}\n")
    if payload.get("sleep"):
        time.sleep(payload["sleep"])
    if payload.get("fail"):
        raise RuntimeError(f"point {payload['index']} failed on purpose")
    rng = np.random.default_rng(payload["seed"])
    rows = payload["rows"]
    return pd.DataFrame(
        {
            "point": np.full(rows, payload["index"], dtype=np.int64),
            "trial": np.arange(rows, dtype=np.int64),
            "latency_ms": rng.exponential(10.0, size=rows),
            "count": rng.integers(0, 100, size=rows),
            "label": [f"x{v}" for v in rng.integers(0, 5, size=rows)],
        }
    )


def slow_first(payload: dict[str, Any]) -> pd.DataFrame:
    """Like :func:`make_frame`, but early tasks sleep longest, so completion order inverts."""
    time.sleep(max(0.0, 0.25 - 0.05 * payload["index"]))
    return make_frame(payload)


def log_lines(path: Path) -> list[int]:
    """Indices logged by :func:`make_frame` calls, in call order."""
    if not path.exists():
        return []
    return [int(line) for line in path.read_text(encoding="utf-8").split()]


def main(argv: list[str]) -> None:
    """Serial sweep of ``N`` tasks sleeping ``SLEEP`` s each into the store ``STORE``."""
    store_dir, n, sleep, log = argv
    tasks = make_tasks(int(n), sleep=float(sleep), log=log)
    run_tasks(tasks, make_frame, store=PointStore(store_dir), executor="serial", progress=False)


if __name__ == "__main__":
    main(sys.argv[1:])
