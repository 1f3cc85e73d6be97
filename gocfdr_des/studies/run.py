"""Run a scenario, whatever its study kind: every sweep point on the chosen executor into a
Parquet point store, then the kind's tables, files and report.

Reports are built from the saved files only. The kinds are in
:mod:`gocfdr_des.studies.registry`.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from gocfdr_des.results import provenance
from gocfdr_des.results.point_store import PointStore, prepare_point_store
from gocfdr_des.scenario.loader import Scenario, load_scenario
from gocfdr_des.studies import sweep
from gocfdr_des.studies.executors import run_tasks
from gocfdr_des.studies.kind import FdrRunResult
from gocfdr_des.studies.latency.kind import RunResult
from gocfdr_des.studies.preflight import preflight
from gocfdr_des.studies.registry import kind_of

__all__ = ["FdrRunResult", "RunResult", "run"]


def run(
    scenario: Scenario | str | Path,
    out_dir: str | Path | None = None,
    *,
    overrides: list[str] | None = None,
    progress: bool = True,
    executor: str = "processes",
    workers: int | None = None,
    dask_address: str | None = None,
    resume: bool = False,
    limits: bool = True,
) -> RunResult | FdrRunResult:
    """Simulate every sweep point; write the kind's tables, thresholds and reports.

    ``executor`` is ``serial``, ``processes`` (the default; one worker per core unless
    ``workers`` is given) or ``dask`` (``dask_address`` of a scheduler, or a local
    cluster). The same seed gives the same results whatever the executor and worker count.
    ``limits=False`` lifts the work and memory limits of :mod:`gocfdr_des.scenario.limits`.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides, limits=limits)
    preflight(scenario)
    kind = kind_of(scenario.spec)
    manifest = provenance.manifest(scenario, kind.name, executor, workers)
    point_store = prepare_point_store(out_dir, manifest, resume)
    tasks = kind.tasks(scenario, Path(out_dir) if out_dir is not None else None)
    chosen = "serial" if executor == "processes" and len(tasks) == 1 else executor
    frames = run_tasks(
        tasks,
        kind.point,
        store=point_store,
        executor=chosen,
        workers=workers,
        dask_address=dask_address,
        resume=resume,
        progress=progress,
        desc=scenario.name,
    )
    order = sorted(range(len(tasks)), key=lambda i: tasks[i].index)
    rows = pd.concat([frames[i] for i in order], ignore_index=True)
    result = kind.tables(scenario, rows, sweep.points_table(scenario))
    if out_dir is not None:
        out = Path(out_dir)
        kind.write(scenario, result, out)
        sweep.write_scenario_files(scenario, out)
        provenance.finish(manifest, chosen)
        PointStore(out).write_manifest(manifest)
        result.out_dir = out
        kind.report(out)
    return result
