"""The fdr study kind (FDR time in the DES): its tasks, result tables and files.

Outputs: ``fdr_summary.csv``, ``breakdown.csv`` (tidy FDR categories, the contract
columns), ``fdr_calls.csv`` (every inference request with its tokens and cost),
``fdr_comparison.csv`` (relative changes next to the paper's), ``fdr_samples.parquet``,
``fdr_trace.csv`` (replication 0), ``fdr_background.csv``, ``thresholds.json``
(Algorithm 1's B1/B2 of the base point), figures and ``report.md``.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from gocfdr_des.results import files
from gocfdr_des.results.store import RunStore
from gocfdr_des.scenario.loader import Scenario
from gocfdr_des.scenario.reference import load_reference
from gocfdr_des.studies import sweep
from gocfdr_des.studies.executors import Task
from gocfdr_des.studies.fdr import tables as fdr_tables
from gocfdr_des.studies.fdr.point import simulate_fdr_point
from gocfdr_des.studies.fdr.report import write_fdr_reports
from gocfdr_des.studies.kind import FdrRunResult, StudyKind
from gocfdr_des.studies.sweep import PointPayload


def tasks(scenario: Scenario, out_dir: Path | None) -> list[Task]:
    """One task per point, in point order."""
    trace = scenario.spec.report.trace
    return sweep.point_tasks(scenario, lambda p: PointPayload(p.index, p.spec, trace))


def result_tables(scenario: Scenario, rows: pd.DataFrame, points: pd.DataFrame) -> FdrRunResult:
    """Faults, summary, breakdown, calls, trace, background and the paper comparison."""
    spec = scenario.spec
    by_kind = {
        k: g.dropna(axis=1, how="all").reset_index(drop=True) for k, g in rows.groupby("kind")
    }
    faults = by_kind["fdr_fault"].merge(points, on="point", how="left")
    summary = fdr_tables.fdr_summary(by_kind["fdr_fault"], points, spec.statistics.confidence)
    tables = {
        "faults": faults,
        "summary": summary,
        "breakdown": fdr_tables.fdr_breakdown(summary),
        "calls": by_kind.get("fdr_call", pd.DataFrame()),
        "trace": by_kind.get("fdr_stage", pd.DataFrame()),
        "background": by_kind.get("fdr_background", pd.DataFrame()),
    }
    if spec.report.reference:
        reference = load_reference(scenario.base_dir / spec.report.reference)
        items = [c.model_dump() for c in reference.comparisons]
        tables["comparison"] = fdr_tables.comparisons(faults, items, spec.seed)
    return FdrRunResult(tables)


def write(scenario: Scenario, result: FdrRunResult, out_dir: Path) -> None:
    """Write the FDR tables, the samples and ``thresholds.json``."""
    runs = RunStore(out_dir)
    tables = result.tables
    runs.write_table(files.FDR_SUMMARY_CSV, tables["summary"])
    runs.write_table(files.BREAKDOWN_CSV, tables["breakdown"])
    runs.write_table(files.FDR_CALLS_CSV, tables["calls"])
    runs.write_table(files.FDR_TRACE_CSV, tables["trace"])
    runs.write_table(files.FDR_BACKGROUND_CSV, tables["background"])
    if "comparison" in tables and len(tables["comparison"].columns):  # none: one framework
        runs.write_table(files.FDR_COMPARISON_CSV, tables["comparison"])
    tables["faults"].to_parquet(runs.path(files.FDR_SAMPLES_PARQUET), index=False)
    runs.write_json(files.THRESHOLDS_JSON, sweep.base_thresholds(scenario))


KIND = StudyKind(
    name="fdr",
    section="fdr",
    tasks=tasks,
    point=simulate_fdr_point,
    tables=result_tables,
    write=write,
    report=write_fdr_reports,
)
