"""Run a loaded scenario: every sweep point (all schemes, all replications) through the DES,
on the chosen executor, into a Parquet point store; then tables, thresholds and reports.

Reports are built from the saved files only (:mod:`gocfdr_des.reporting`).
"""

from __future__ import annotations

import hashlib
import json
import math
import platform
import subprocess
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from gocfdr_des import __version__
from gocfdr_des.offloading.algorithm1 import OffloadPolicy
from gocfdr_des.offloading.latency import detection_latency_s, latency_curve_s
from gocfdr_des.offloading.scheme_costs import DetectionModel
from gocfdr_des.offloading.thresholds import offloading_thresholds
from gocfdr_des.results import store
from gocfdr_des.results.point_store import PointStore, prepare_point_store
from gocfdr_des.rng import stream
from gocfdr_des.scenario.loader import Point, Scenario, load_scenario
from gocfdr_des.scenario.reference import load_reference
from gocfdr_des.studies.executors import Task, run_tasks
from gocfdr_des.studies.latency import tables as aggregate
from gocfdr_des.studies.latency.point import PointPayload, simulate_point

BANDWIDTH_KEY = "channel.uplink.bandwidth"


@dataclass
class RunResult:
    breakdown: pd.DataFrame
    summary: pd.DataFrame
    per_ue: pd.DataFrame
    samples: pd.DataFrame
    trace: pd.DataFrame
    frames: pd.DataFrame
    curves: pd.DataFrame
    link_budget: pd.DataFrame
    thresholds: dict[str, Any]
    online: pd.DataFrame | None = None
    windows: pd.DataFrame | None = None
    out_dir: Path | None = None


@dataclass
class FdrRunResult:
    """Tables of an FDR run (``summary``, ``breakdown``, ``calls``, ``faults``, ``trace``,
    ``comparison``)."""

    tables: dict[str, pd.DataFrame]
    out_dir: Path | None = None

    @property
    def summary(self) -> pd.DataFrame:
        return self.tables["summary"]

    @property
    def breakdown(self) -> pd.DataFrame:
        return self.tables.get("breakdown", self.tables.get("episodes"))


def _decision_row(policy: OffloadPolicy, point: Point) -> dict[str, Any]:
    decision = policy.choose(point.spec.channel.uplink.bandwidth_hz)
    return {
        "bandwidth_hz": decision.bandwidth_hz,
        "strategy": decision.strategy,
        "task_level": decision.task_level_scheme,
        "motion_level": decision.motion_level_scheme,
    }


def _group_key(point: Point) -> tuple:
    return tuple(sorted((k, str(v)) for k, v in point.overrides.items() if k != BANDWIDTH_KEY))


def _curve_range_hz(scenario: Scenario, thresholds: list[float]) -> tuple[float, float]:
    report = scenario.spec.report
    swept = [p.spec.channel.uplink.bandwidth_hz for p in scenario.points]
    candidates = swept + [t for t in thresholds if 0 < t < math.inf]
    lo = report.curve_min_hz or min(candidates) / 2
    hi = report.curve_max_hz or max(candidates) * 2
    return lo, max(hi, lo * 10)


def _git_commit() -> str | None:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            cwd=Path(__file__).parent,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else None


def config_hash(scenario: Scenario) -> str:
    """Hash of every point's resolved spec: a resumed run must have the same one."""
    blob = json.dumps(
        [p.spec.model_dump(mode="json") for p in scenario.points], sort_keys=True
    ).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def _points_table(scenario: Scenario) -> pd.DataFrame:
    rows = []
    for point in scenario.points:
        row: dict[str, Any] = {
            "point": point.index,
            "bandwidth_hz": point.spec.channel.uplink.bandwidth_hz,
        }
        for key, value in point.overrides.items():
            row[key] = value if isinstance(value, int | float | str) else json.dumps(value)
        rows.append(row)
    return pd.DataFrame(rows)


def _manifest(scenario: Scenario, executor: str, workers: int | None) -> dict[str, Any]:
    return {
        "scenario": scenario.name,
        "source": Path(scenario.source).as_posix(),
        "description": scenario.spec.description,
        "seed": scenario.spec.seed,
        "points": len(scenario.points),
        "swept_keys": scenario.swept_keys,
        "config_hash": config_hash(scenario),
        "package_version": __version__,
        "git_commit": _git_commit(),
        "python": platform.python_version(),
        "executor": executor,
        "workers": workers,
        "started_utc": datetime.now(UTC).isoformat(timespec="seconds"),
    }


def _analytic_thresholds(scenario: Scenario) -> tuple[list[dict[str, Any]], list[dict]]:
    groups: dict[tuple, Point] = {}
    for point in scenario.points:
        groups.setdefault(_group_key(point), point)
    entries, curve_rows = [], []
    for group_index, (key, point) in enumerate(groups.items()):
        spec = point.spec
        entry: dict[str, Any] = {"group": group_index, "overrides": dict(key)}
        marks: list[float] = []
        if spec.thresholds.enabled:
            found = offloading_thresholds(spec)
            policy = OffloadPolicy.from_thresholds(found)
            entry.update(
                {
                    "B1_hz": found.b1_hz,
                    "B2_hz": found.b2_hz,
                    "B1_note": found.b1.note,
                    "B2_note": found.b2.note,
                    "regions": policy.regions(),
                    "decisions": [
                        _decision_row(policy, p) for p in scenario.points if _group_key(p) == key
                    ],
                }
            )
            marks = [found.b1_hz, found.b2_hz]
        entry["points"] = [p.index for p in scenario.points if _group_key(p) == key]
        entries.append(entry)
        lo, hi = _curve_range_hz(scenario, marks)
        grid = list(np.geomspace(lo, hi, spec.report.curve_points))
        for scheme in spec.schemes:
            for bandwidth, latency in zip(grid, latency_curve_s(spec, scheme, grid), strict=True):
                curve_rows.append(
                    {
                        "group": group_index,
                        "bandwidth_hz": bandwidth,
                        "scheme": scheme,
                        "latency_ms": latency * 1e3,
                    }
                )
    return entries, curve_rows


def _des_thresholds(scenario: Scenario, faults: pd.DataFrame, groups: list[dict]) -> None:
    spec = scenario.spec
    needed = {"local_task", "local_motion", "edge"}
    if not needed <= set(spec.schemes):
        return
    bandwidth_of = {p.index: p.spec.channel.uplink.bandwidth_hz for p in scenario.points}
    for group in groups:
        members = group["points"]
        if len({bandwidth_of[p] for p in members}) < 2:
            continue
        part = faults[faults["point"].isin(members)]
        rng = stream(spec.seed, "bootstrap", group["group"])
        group["des"] = {
            statistic: aggregate.des_thresholds(
                part,
                {p: bandwidth_of[p] for p in members},
                statistic=statistic,
                bootstrap=spec.report.bootstrap,
                rng=rng,
                confidence=spec.statistics.confidence,
            )
            for statistic in ("mean", "p95")
        }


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
) -> RunResult | FdrRunResult:
    """Simulate every sweep point and scheme; compute B1/B2; write results and reports.

    ``executor`` is ``serial``, ``processes`` (the default; one worker per core unless
    ``workers`` is given) or ``dask`` (``dask_address`` of a scheduler, or a local
    cluster). The same seed gives the same results whatever the executor and worker count.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides)
    spec = scenario.spec
    manifest = _manifest(scenario, executor, workers)
    if spec.fdr is not None:  # FDR time, in the DES alone or co-simulated with MuJoCo
        if spec.cosim is not None:
            from gocfdr_des.studies.cosim.run import run_cosim_scenario as run_scenario
        else:
            from gocfdr_des.studies.fdr.run import run_fdr_scenario as run_scenario
        tables = run_scenario(
            scenario,
            out_dir,
            progress=progress,
            executor=executor,
            workers=workers,
            dask_address=dask_address,
            resume=resume,
            manifest=manifest,
            points=_points_table(scenario),
        )
        return FdrRunResult(tables, Path(out_dir) if out_dir is not None else None)
    point_store = prepare_point_store(out_dir, manifest, resume)
    tasks = [
        Task(p.index, f"point-{p.index:05d}", PointPayload(p.index, p.spec, spec.report.trace))
        for p in scenario.points
    ]
    # longest first (the analytic latency of all schemes is a cost proxy): the pool then
    # ends with short points and its workers finish together
    cost = {
        p.index: sum(detection_latency_s(p.spec, scheme) for scheme in p.spec.schemes)
        for p in scenario.points
    }
    tasks.sort(key=lambda task: -cost[task.index])
    chosen = executor
    if executor == "processes" and len(tasks) == 1:
        chosen = "serial"
    frames = run_tasks(
        tasks,
        simulate_point,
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
    kinds = aggregate.split_kinds(rows)
    points = _points_table(scenario)
    faults, ues = kinds["fault"], kinds["ue"]
    stats = spec.statistics
    breakdown = aggregate.breakdown_table(faults, ues, points)
    summary = aggregate.summary_table(
        faults,
        points,
        deadline_s=stats.deadline_s,
        quantiles=stats.quantiles,
        confidence=stats.confidence,
    )
    per_ue = aggregate.per_ue_table(faults, ues, points, stats.deadline_s)
    groups, curve_rows = _analytic_thresholds(scenario)
    online = None
    if spec.online is not None:
        online = aggregate.online_table(faults, kinds["window"], points, stats.confidence)
    else:
        _des_thresholds(scenario, faults, groups)
    thresholds = {k: v for k, v in groups[0].items() if k not in ("group", "overrides", "points")}
    thresholds["groups"] = groups
    budgets = []
    for point in scenario.points:
        budget = DetectionModel(point.spec).uplink.at(point.spec.channel.uplink.bandwidth_hz)
        budgets.append({"point": point.index, **budget.as_dict()})
    budget_table = pd.DataFrame(budgets).drop(columns="bandwidth_hz")
    result = RunResult(
        breakdown=breakdown,
        summary=summary,
        per_ue=per_ue,
        samples=faults,
        trace=kinds["trace"],
        frames=kinds["frame"],
        curves=pd.DataFrame(curve_rows),
        link_budget=points.merge(budget_table, on="point"),
        thresholds=thresholds,
        online=online,
        windows=kinds["window"],
    )
    if out_dir is not None:
        manifest["finished_utc"] = datetime.now(UTC).isoformat(timespec="seconds")
        manifest["executor"] = chosen
        _write(scenario, result, Path(out_dir), manifest)
    return result


def _write(scenario: Scenario, result: RunResult, out_dir: Path, manifest: dict) -> None:
    from gocfdr_des.studies.latency.report import write_reports

    runs = store.RunStore(out_dir)
    runs.write_table(store.BREAKDOWN_CSV, result.breakdown)
    runs.write_table(store.SUMMARY_CSV, result.summary)
    runs.write_table(store.PER_UE_CSV, result.per_ue)
    runs.write_table(store.TRACE_CSV, result.trace)
    runs.write_table(store.FRAMES_CSV, result.frames)
    runs.write_table(store.CURVES_CSV, result.curves)
    runs.write_table(store.LINK_BUDGET_CSV, result.link_budget)
    result.samples.to_parquet(out_dir / store.SAMPLES_PARQUET, index=False)
    if result.online is not None:
        runs.write_table(store.ONLINE_CSV, result.online)
        runs.write_table(store.WINDOWS_CSV, result.windows)
    runs.write_json(store.THRESHOLDS_JSON, result.thresholds)
    runs.write_json(store.SCENARIO_JSON, scenario.spec.model_dump(mode="json", by_alias=True))
    reference = scenario.spec.report.reference
    if reference:
        ref = load_reference(scenario.base_dir / reference)
        runs.write_json(store.REFERENCE_JSON, ref.model_dump(mode="json"))
    PointStore(out_dir).write_manifest(manifest)
    result.out_dir = out_dir
    write_reports(out_dir)
