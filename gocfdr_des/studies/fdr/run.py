"""Run a scenario with an ``fdr`` section: every point's framework through the FDR DES, on
the chosen executor, into the point store; then FDR tables and reports.

Outputs (``DIR``): ``fdr_summary.csv``, ``breakdown.csv`` (tidy FDR categories, the
contract columns), ``fdr_calls.csv`` (every inference request with its tokens and cost),
``fdr_comparison.csv`` (relative changes next to the paper's), ``fdr_samples.parquet``,
``fdr_trace.csv`` (replication 0), ``thresholds.json`` (Algorithm 1's B1/B2 of the base
point), figures and ``report.md``.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pandas as pd

from gocfdr_des.offloading.thresholds import offloading_thresholds
from gocfdr_des.results import store
from gocfdr_des.results.point_store import PointStore, prepare_point_store
from gocfdr_des.scenario.loader import Scenario
from gocfdr_des.scenario.reference import load_reference
from gocfdr_des.studies.executors import Task, run_tasks
from gocfdr_des.studies.fdr import tables as fdr_aggregate
from gocfdr_des.studies.fdr.point import simulate_fdr_point
from gocfdr_des.studies.latency.point import PointPayload

FDR_SUMMARY_CSV = "fdr_summary.csv"
FDR_CALLS_CSV = "fdr_calls.csv"
FDR_COMPARISON_CSV = "fdr_comparison.csv"
FDR_SAMPLES_PARQUET = "fdr_samples.parquet"
FDR_TRACE_CSV = "fdr_trace.csv"
FDR_BACKGROUND_CSV = "fdr_background.csv"


def _threshold_json(scenario: Scenario) -> dict[str, Any]:
    thresholds = offloading_thresholds(scenario.spec)
    return {
        "B1_hz": thresholds.b1_hz,
        "B2_hz": thresholds.b2_hz,
        "note": "Algorithm 1 thresholds of the base point's representations; GoC picks its "
        "detection scheme per fault level from them at each point's bandwidth",
    }


def run_fdr_scenario(
    scenario: Scenario,
    out_dir: str | Path | None,
    *,
    progress: bool,
    executor: str,
    workers: int | None,
    dask_address: str | None,
    resume: bool,
    manifest: dict[str, Any],
    points: pd.DataFrame,
) -> dict[str, pd.DataFrame]:
    spec = scenario.spec
    point_store = prepare_point_store(out_dir, manifest, resume)
    tasks = [
        Task(p.index, f"point-{p.index:05d}", PointPayload(p.index, p.spec, spec.report.trace))
        for p in scenario.points
    ]
    chosen = "serial" if executor == "processes" and len(tasks) == 1 else executor
    frames = run_tasks(
        tasks,
        simulate_fdr_point,
        store=point_store,
        executor=chosen,
        workers=workers,
        dask_address=dask_address,
        resume=resume,
        progress=progress,
        desc=scenario.name,
    )
    rows = pd.concat(frames, ignore_index=True)
    by_kind = {
        k: g.dropna(axis=1, how="all").reset_index(drop=True) for k, g in rows.groupby("kind")
    }
    faults = by_kind["fdr_fault"].merge(points, on="point", how="left")
    summary = fdr_aggregate.fdr_summary(by_kind["fdr_fault"], points, spec.statistics.confidence)
    tables = {
        "faults": faults,
        "summary": summary,
        "breakdown": fdr_aggregate.fdr_breakdown(summary),
        "calls": by_kind.get("fdr_call", pd.DataFrame()),
        "trace": by_kind.get("fdr_stage", pd.DataFrame()),
        "background": by_kind.get("fdr_background", pd.DataFrame()),
    }
    reference = None
    if spec.report.reference:
        reference = load_reference(scenario.base_dir / spec.report.reference)
        items = [c.model_dump() for c in reference.comparisons]
        tables["comparison"] = fdr_aggregate.comparisons(faults, items, spec.seed)
    if out_dir is not None:
        out = Path(out_dir)
        runs = store.RunStore(out)
        runs.write_table(FDR_SUMMARY_CSV, tables["summary"])
        runs.write_table(store.BREAKDOWN_CSV, tables["breakdown"])
        runs.write_table(FDR_CALLS_CSV, tables["calls"])
        runs.write_table(FDR_TRACE_CSV, tables["trace"])
        runs.write_table(FDR_BACKGROUND_CSV, tables["background"])
        if "comparison" in tables:
            runs.write_table(FDR_COMPARISON_CSV, tables["comparison"])
        faults.to_parquet(out / FDR_SAMPLES_PARQUET, index=False)
        runs.write_json(store.THRESHOLDS_JSON, _threshold_json(scenario))
        runs.write_json(store.SCENARIO_JSON, spec.model_dump(mode="json", by_alias=True))
        if reference is not None:
            runs.write_json(store.REFERENCE_JSON, reference.model_dump(mode="json"))
        manifest["finished_utc"] = datetime.now(UTC).isoformat(timespec="seconds")
        manifest["executor"] = chosen
        manifest["kind"] = "fdr"
        PointStore(out).write_manifest(manifest)
        from gocfdr_des.studies.fdr.report import write_fdr_reports

        write_fdr_reports(out)
    return tables
