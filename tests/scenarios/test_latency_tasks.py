"""Latency runs split each point into one pool task per scheme: every (point, scheme) is in
exactly one task, the costliest go first, and the rows do not depend on the split."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from gocfdr_des.scenario.loader import load_scenario
from gocfdr_des.studies.latency.kind import tasks
from gocfdr_des.studies.latency.point import simulate_point
from gocfdr_des.studies.sweep import PointPayload

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
SMALL = ["replications.count=3", "sweep.grid.channel.uplink.bandwidth=[5 MHz, 1 GHz]"]


def test_one_task_per_point_and_scheme_costliest_first() -> None:
    scenario = load_scenario(SCENARIOS / "examples/fading_sweep.yaml", SMALL)
    found = tasks(scenario, None)
    schemes = scenario.spec.schemes
    assert len(found) == len(scenario.points) * len(schemes)
    assert len({t.key for t in found}) == len(found)
    in_order = sorted(found, key=lambda t: t.index)
    assert [t.index for t in in_order] == list(range(len(found)))
    assert [(t.payload.index, t.payload.schemes) for t in in_order] == [
        (p.index, (s,)) for p in scenario.points for s in schemes
    ]
    assert found[0].key == "point-00001-edge"  # raw frames at 1 GHz: 4 steps at ~9 frames/s
    assert found[-1].key == "point-00000-edge"  # raw frames at 5 MHz: under one frame/s


def test_rows_are_the_same_however_the_schemes_are_split() -> None:
    scenario = load_scenario(SCENARIOS / "examples/fading_sweep.yaml", SMALL)
    point = scenario.points[0]
    whole = simulate_point(PointPayload(point.index, point.spec))
    parts = [
        simulate_point(PointPayload(point.index, point.spec, True, (scheme,)))
        for scheme in point.spec.schemes
    ]
    pd.testing.assert_frame_equal(pd.concat(parts, ignore_index=True), whole, check_exact=True)


def test_online_points_stay_whole() -> None:
    scenario = load_scenario(
        SCENARIOS / "examples/online_step.yaml", ["replications.count=2"], limits=False
    )
    found = tasks(scenario, None)
    assert [t.key for t in found] == [f"point-{p.index:05d}" for p in scenario.points]
    assert all(t.payload.schemes is None for t in found)
