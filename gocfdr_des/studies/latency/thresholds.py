"""The latency study's offloading thresholds: analytic B1/B2 with Algorithm 1's decisions and
latency curves per group of points, and the DES thresholds bootstrapped from the samples."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from gocfdr_des.offloading.algorithm1 import OffloadPolicy
from gocfdr_des.offloading.latency import latency_curve_s
from gocfdr_des.offloading.thresholds import offloading_thresholds
from gocfdr_des.rng import stream
from gocfdr_des.scenario.loader import Point, Scenario
from gocfdr_des.studies.latency import tables

BANDWIDTH_KEY = "channel.uplink.bandwidth"


def _decision_row(policy: OffloadPolicy, point: Point) -> dict[str, Any]:
    decision = policy.choose(point.spec.channel.uplink.bandwidth_hz)
    return {
        "bandwidth_hz": decision.bandwidth_hz,
        "strategy": decision.strategy,
        "task_level": decision.task_level_scheme,
        "motion_level": decision.motion_level_scheme,
    }


def group_key(point: Point) -> tuple:
    """The point's overrides other than the bandwidth: points sharing it form one group."""
    return tuple(sorted((k, str(v)) for k, v in point.overrides.items() if k != BANDWIDTH_KEY))


def _curve_range_hz(scenario: Scenario, thresholds: list[float]) -> tuple[float, float]:
    report = scenario.spec.report
    swept = [p.spec.channel.uplink.bandwidth_hz for p in scenario.points]
    candidates = swept + [t for t in thresholds if 0 < t < math.inf]
    lo = report.curve_min_hz or min(candidates) / 2
    hi = report.curve_max_hz or max(candidates) * 2
    return lo, max(hi, lo * 10)


def analytic_thresholds(scenario: Scenario) -> tuple[list[dict[str, Any]], list[dict]]:
    """Per group: B1/B2, Algorithm 1's regions and decisions; and the analytic curve rows."""
    groups: dict[tuple, Point] = {}
    for point in scenario.points:
        groups.setdefault(group_key(point), point)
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
                        _decision_row(policy, p) for p in scenario.points if group_key(p) == key
                    ],
                }
            )
            marks = [found.b1_hz, found.b2_hz]
        entry["points"] = [p.index for p in scenario.points if group_key(p) == key]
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


def add_des_thresholds(scenario: Scenario, faults: pd.DataFrame, groups: list[dict]) -> None:
    """Add each group's bootstrapped DES thresholds (mean and p95) to its entry, in place."""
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
            statistic: tables.des_thresholds(
                part,
                {p: bandwidth_of[p] for p in members},
                statistic=statistic,
                bootstrap=spec.report.bootstrap,
                rng=rng,
                confidence=spec.statistics.confidence,
            )
            for statistic in ("mean", "p95")
        }


def thresholds_json(groups: list[dict[str, Any]]) -> dict[str, Any]:
    """``thresholds.json``: the first group's entry at the top level, and every group."""
    thresholds = {k: v for k, v in groups[0].items() if k not in ("group", "overrides", "points")}
    thresholds["groups"] = groups
    return thresholds
