"""Run a loaded scenario: every sweep point x scheme through the DES, plus thresholds.

Writes the tidy results of :mod:`gocfdr_des.results.store` and then the reports, which are
built from those saved files only.
"""

from __future__ import annotations

import hashlib
import json
import math
import platform
import subprocess
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm import tqdm

from gocfdr_des import __version__
from gocfdr_des.analytic import latency_curve_s
from gocfdr_des.detection import DetectionModel
from gocfdr_des.offload import OffloadPolicy, offloading_thresholds
from gocfdr_des.results import store
from gocfdr_des.results.records import FRAME_COLUMNS, TRACE_COLUMNS
from gocfdr_des.scenario.loader import Point, Scenario, load_scenario
from gocfdr_des.scenario.reference import load_reference
from gocfdr_des.sim.engine import DetectionRun, simulate_detection
from gocfdr_des.stages import END_TO_END_STAGE, FRAME_WAIT_STAGE, QUEUEING_STAGE

BANDWIDTH_KEY = "channel.uplink.bandwidth"


@dataclass
class RunResult:
    breakdown: pd.DataFrame
    trace: pd.DataFrame
    frames: pd.DataFrame
    curves: pd.DataFrame
    link_budget: pd.DataFrame
    thresholds: dict[str, Any]
    out_dir: Path | None = None
    extra: dict[str, Any] = field(default_factory=dict)


def _breakdown_rows(point: Point, run: DetectionRun, model: DetectionModel) -> list[dict]:
    """Tidy rows of the detecting frame: frame wait, each step, queueing, end to end."""
    frame = run.detecting_frame
    analytic_s = {c.step.stage: c.duration_s for c in model.costed_steps(run.scheme)}
    common = {
        "point": point.index,
        "bandwidth_hz": run.bandwidth_hz,
        "scheme": run.scheme,
        **point.overrides,
    }
    counters = {
        "frames_captured": run.frames_captured,
        "frames_dropped": run.frames_dropped,
        "detecting_frame": frame.frame,
    }

    def row(stage, location, latency_s, analytic, representation=None, payload=None) -> dict:
        return {
            **common,
            "stage": stage,
            "location": location,
            "representation": representation,
            "latency_ms": latency_s * 1e3,
            "analytic_ms": analytic * 1e3,
            "payload_bytes": payload,
            **counters,
        }

    rows = [row(FRAME_WAIT_STAGE, "camera", frame.capture_s - run.fault_time_s, 0.0)]
    queueing_s = (frame.admitted_s or frame.capture_s) - frame.capture_s
    for record in run.detecting_trace():
        queueing_s += record.start_s - record.request_s
        rows.append(
            row(
                record.stage,
                record.location,
                record.end_s - record.start_s,
                analytic_s[record.stage],
                record.representation,
                record.payload_bytes,
            )
        )
    rows.append(row(QUEUEING_STAGE, "all", queueing_s, 0.0))
    rows.append(row(END_TO_END_STAGE, "all", run.detection_latency_s, sum(analytic_s.values())))
    return rows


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
    blob = json.dumps(
        [p.spec.model_dump(mode="json") for p in scenario.points], sort_keys=True
    ).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def run(
    scenario: Scenario | str | Path,
    out_dir: str | Path | None = None,
    *,
    overrides: list[str] | None = None,
    progress: bool = True,
) -> RunResult:
    """Simulate every sweep point and scheme; compute B1/B2; write results and reports."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides)
    breakdown_rows: list[dict] = []
    trace_frames: list[pd.DataFrame] = []
    frame_tables: list[pd.DataFrame] = []
    budget_rows: list[dict] = []
    jobs = [(p, s) for p in scenario.points for s in p.spec.schemes]
    bar = tqdm(jobs, desc=f"{scenario.name}", unit="run", disable=not progress, leave=False)
    for point, scheme in bar:
        model = DetectionModel(point.spec)
        result = simulate_detection(point.spec, scheme)
        breakdown_rows.extend(_breakdown_rows(point, result, model))
        tags = {"point": point.index, "scheme": scheme}
        trace_frames.append(pd.DataFrame(result.trace, columns=TRACE_COLUMNS).assign(**tags))
        frame_tables.append(pd.DataFrame(result.frames, columns=FRAME_COLUMNS).assign(**tags))
    for point in scenario.points:
        budget = DetectionModel(point.spec).uplink.at(point.spec.channel.uplink.bandwidth_hz)
        budget_rows.append({"point": point.index, **point.overrides, **budget.as_dict()})

    groups: dict[tuple, Point] = {}
    for point in scenario.points:
        groups.setdefault(_group_key(point), point)
    threshold_groups = []
    curve_rows = []
    for group_index, (key, point) in enumerate(groups.items()):
        spec = point.spec
        entry: dict[str, Any] = {"group": group_index, "overrides": dict(key)}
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
        else:
            marks = []
        threshold_groups.append(entry)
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
    thresholds = {k: v for k, v in threshold_groups[0].items() if k not in ("group", "overrides")}
    thresholds["groups"] = threshold_groups
    result = RunResult(
        breakdown=pd.DataFrame(breakdown_rows),
        trace=pd.concat(trace_frames, ignore_index=True),
        frames=pd.concat(frame_tables, ignore_index=True),
        curves=pd.DataFrame(curve_rows),
        link_budget=pd.DataFrame(budget_rows),
        thresholds=thresholds,
    )
    if out_dir is not None:
        _write(scenario, result, Path(out_dir))
    return result


def _write(scenario: Scenario, result: RunResult, out_dir: Path) -> None:
    from gocfdr_des.reporting.report import write_reports

    runs = store.RunStore(out_dir)
    runs.write_table(store.BREAKDOWN_CSV, result.breakdown)
    runs.write_table(store.TRACE_CSV, result.trace)
    runs.write_table(store.FRAMES_CSV, result.frames)
    runs.write_table(store.CURVES_CSV, result.curves)
    runs.write_table(store.LINK_BUDGET_CSV, result.link_budget)
    runs.write_json(store.THRESHOLDS_JSON, result.thresholds)
    runs.write_json(store.SCENARIO_JSON, scenario.spec.model_dump(mode="json", by_alias=True))
    reference = scenario.spec.report.reference
    if reference:
        ref = load_reference(scenario.base_dir / reference)
        runs.write_json(store.REFERENCE_JSON, ref.model_dump(mode="json"))
    runs.write_json(
        store.MANIFEST_JSON,
        {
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
            "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        },
    )
    result.out_dir = out_dir
    write_reports(out_dir)
