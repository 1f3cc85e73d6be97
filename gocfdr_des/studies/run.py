"""Run a scenario, whatever its study kind: every sweep point on the chosen executor into a
Parquet point store, then the kind's tables, files and report.

Reports are built from the saved files only. The kinds are in
:mod:`gocfdr_des.studies.registry`. The result says what it holds: ``print(result)`` one
line, ``print(result.overview())`` a few (kind, points, output folder, B1/B2, the tables
with their shapes).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from gocfdr_des.errors import RunInterrupted, ScenarioError
from gocfdr_des.results import provenance
from gocfdr_des.results.outdir import OutputFolder
from gocfdr_des.results.point_store import PointStore
from gocfdr_des.scenario.loader import Scenario, load_scenario
from gocfdr_des.studies import sweep
from gocfdr_des.studies.executors import check_executor_options, run_tasks
from gocfdr_des.studies.kind import ResultOverview, StudyKind, TablesResult
from gocfdr_des.studies.latency.kind import RunResult
from gocfdr_des.studies.preflight import preflight
from gocfdr_des.studies.registry import kind_of

__all__ = ["ResultOverview", "RunResult", "TablesResult", "run"]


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
    force: bool = False,
) -> RunResult | TablesResult:
    """Simulate every sweep point; write the kind's tables, thresholds and reports.

    ``executor`` is ``serial``, ``processes`` (the default; one worker per core unless
    ``workers`` is given) or ``dask`` (``dask_address`` of a scheduler, or a local
    cluster). The same seed gives the same results whatever the executor and worker count.
    ``limits=False`` lifts the work and memory limits of :mod:`gocfdr_des.scenario.limits`.

    ``out_dir`` must be new, empty, or hold a run of the same configuration (``resume``
    continues it); ``force`` writes into another folder anyway, keeping the files the
    tool did not write. See :mod:`gocfdr_des.results.outdir`. Safe to call from a script
    without an ``if __name__ == "__main__"`` guard: the workers never re-import it.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides, limits=limits)
    preflight(scenario)
    kind = kind_of(scenario.spec)
    check_executor_options(executor, workers, dask_address)
    manifest = provenance.manifest(scenario, kind.name, executor, workers)
    folder = None
    point_store = None
    if out_dir is not None:
        folder = OutputFolder(out_dir, manifest, resume=resume, force=force)
        point_store = folder.open()
    elif resume:
        raise ScenarioError("resume needs an output folder to continue", path="resume")
    options = {
        "workers": workers,
        "dask_address": dask_address,
        "resume": resume,
        "progress": progress,
    }
    try:
        return _run(scenario, kind, manifest, folder, point_store, executor, options)
    except ScenarioError:
        if folder is not None:  # refused before any point (e.g. no Dask scheduler answers)
            folder.discard_if_unused()
        raise
    finally:
        if folder is not None:
            folder.release()


def _run(
    scenario: Scenario,
    kind: StudyKind,
    manifest: dict[str, Any],
    folder: OutputFolder | None,
    point_store: PointStore | None,
    executor: str,
    options: dict[str, Any],
) -> RunResult | TablesResult:
    out = folder.out if folder is not None else None
    tasks = kind.tasks(scenario, out)
    chosen = "serial" if executor == "processes" and len(tasks) == 1 else executor
    try:
        frames = run_tasks(
            tasks,
            kind.point,
            store=point_store,
            executor=chosen,
            desc=kind.progress_label(scenario, tasks),
            unit=kind.task_unit,
            tasks_per_worker=kind.tasks_per_worker(scenario),
            **options,
        )
    except KeyboardInterrupt:
        saved = sum(point_store.has(t.key) for t in tasks) if point_store is not None else 0
        raise RunInterrupted(saved, len(tasks), str(out) if out is not None else None) from None
    order = sorted(range(len(tasks)), key=lambda i: tasks[i].index)
    rows = pd.concat([frames[i] for i in order], ignore_index=True)
    result = kind.tables(scenario, rows, sweep.points_table(scenario))
    if isinstance(result, ResultOverview):
        result.record_run(kind.name, scenario.name, len(scenario.points))
    if folder is not None:
        kind.write(scenario, result, out)
        sweep.write_scenario_files(scenario, out)
        provenance.finish(manifest, chosen)
        store = PointStore(out)
        store.write_manifest(manifest)
        result.out_dir = out
        kind.report(out)
        folder.close(manifest)
        store.write_manifest(manifest)
    return result
