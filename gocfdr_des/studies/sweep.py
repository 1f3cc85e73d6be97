"""What every study kind shares about a sweep: its points table, the point payload, one task
per point, the base point's Algorithm 1 thresholds, the resolved scenario and reference files."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from gocfdr_des.offloading.thresholds import offloading_thresholds
from gocfdr_des.results import files
from gocfdr_des.results.store import RunStore
from gocfdr_des.scenario.loader import Point, Scenario
from gocfdr_des.scenario.reference import load_reference
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.studies.executors import Task


@dataclass(frozen=True)
class PointPayload:
    """What a worker needs to simulate one sweep point of the latency and fdr kinds."""

    index: int
    spec: ScenarioSpec
    record_trace: bool = True
    schemes: tuple[str, ...] | None = None
    """The latency kind's schemes to run at this point (``None``: all of ``spec.schemes``)."""


def points_table(scenario: Scenario) -> pd.DataFrame:
    """One row per sweep point: its index, bandwidth and swept overrides."""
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


def point_tasks(scenario: Scenario, payload: Callable[[Point], Any]) -> list[Task]:
    """One task per sweep point, in point order, keyed ``point-NNNNN``."""
    return [Task(p.index, f"point-{p.index:05d}", payload(p)) for p in scenario.points]


def base_thresholds(scenario: Scenario) -> dict[str, Any]:
    """``thresholds.json`` of an FDR-time run: Algorithm 1's B1/B2 of the base point."""
    thresholds = offloading_thresholds(scenario.spec)
    return {
        "B1_hz": thresholds.b1_hz,
        "B2_hz": thresholds.b2_hz,
        "note": "Algorithm 1 thresholds of the base point's representations; GoC picks its "
        "detection scheme per fault level from them at each point's bandwidth",
    }


def write_scenario_files(scenario: Scenario, out_dir: Path) -> None:
    """Write the resolved scenario and, if the scenario names one, its reference."""
    runs = RunStore(out_dir)
    spec = scenario.spec
    runs.write_json(files.SCENARIO_JSON, spec.model_dump(mode="json", by_alias=True))
    if spec.report.reference:
        reference = load_reference(scenario.base_dir / spec.report.reference)
        runs.write_json(files.REFERENCE_JSON, reference.model_dump(mode="json"))
