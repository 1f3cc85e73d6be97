"""B1/B2 against swept crossings and Algorithm 1 against the fastest scheme."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gocfdr_des.offloading.algorithm1 import OffloadPolicy
from gocfdr_des.offloading.latency import latency_curve_s
from gocfdr_des.offloading.thresholds import Crossing, crossing_bandwidth, offloading_thresholds
from gocfdr_des.scenario import load_scenario
from gocfdr_des.studies.run import run


def _sign_change_bracket(bandwidths, a, b):
    diff = np.asarray(a) - np.asarray(b)
    idx = np.flatnonzero(np.diff(np.sign(diff)) != 0)
    assert len(idx) == 1, "expected exactly one crossing in the sweep"
    return bandwidths[idx[0]], bandwidths[idx[0] + 1]


@pytest.mark.parametrize("name", ["table2_path", "pointcloud_path"])
def test_thresholds_sit_where_swept_curves_cross(name, request) -> None:
    spec = load_scenario(request.getfixturevalue(name)).spec
    found = offloading_thresholds(spec)
    grid = list(np.geomspace(1e6, 1e10, 2001))
    edge = latency_curve_s(spec, "edge", grid)
    for local, threshold in (("local_motion", found.b1_hz), ("local_task", found.b2_hz)):
        lo, hi = _sign_change_bracket(grid, latency_curve_s(spec, local, grid), edge)
        assert lo <= threshold <= hi


def test_policy_picks_fastest_scheme_at_every_swept_bandwidth(pointcloud_path) -> None:
    result = run(pointcloud_path, progress=False, executor="serial")
    policy = OffloadPolicy(result.thresholds["B1_hz"], result.thresholds["B2_hz"])
    ends = result.breakdown[result.breakdown["stage"] == "end_to_end"]
    table = ends.pivot(index="bandwidth_hz", columns="scheme", values="latency_ms")
    assert len(table) == 31
    for bandwidth_hz, row in table.iterrows():
        decision = policy.choose(bandwidth_hz)
        task_best = min(("local_task", "edge"), key=lambda s: row[s])
        motion_best = min(("local_motion", "edge"), key=lambda s: row[s])
        assert decision.task_level_scheme == task_best
        assert decision.motion_level_scheme == motion_best
    strategies = {policy.choose(b).strategy for b in table.index}
    assert strategies == {"local", "hybrid", "edge"}


def test_algorithm_1_regions() -> None:
    policy = OffloadPolicy(b1_hz=10e6, b2_hz=200e6)
    assert policy.choose(10e6).strategy == "local"  # B <= B1
    assert policy.choose(10.0001e6).strategy == "hybrid"
    assert policy.choose(200e6).strategy == "hybrid"  # B1 < B <= B2
    assert policy.choose(200.0001e6).strategy == "edge"
    regions = policy.regions()
    assert [r["strategy"] for r in regions] == ["local", "hybrid", "edge"]
    assert regions[0]["from_hz"] == 0 and regions[-1]["to_hz"] is None


def test_inverse_order_is_named() -> None:
    policy = OffloadPolicy(b1_hz=300e6, b2_hz=50e6)
    assert policy.choose(100e6).strategy == "inverse_hybrid"


def test_no_crossing_reports_the_winner() -> None:
    always_edge = crossing_bandwidth(lambda b: -1.0, 1e3, 1e9, "local_task")
    always_local = crossing_bandwidth(lambda b: 1.0, 1e3, 1e9, "local_task")
    assert always_edge.bandwidth_hz == 0.0 and "edge is faster" in always_edge.note
    assert always_local.bandwidth_hz == math.inf and "local_task is faster" in always_local.note
    assert not always_edge.found and not always_local.found
    assert OffloadPolicy(0.0, math.inf).choose(1e6).strategy == "hybrid"


def test_crossing_root_is_accurate() -> None:
    found = crossing_bandwidth(lambda b: 1.0 / b - 1e-7, 1e3, 1e12, "x")
    assert isinstance(found, Crossing)
    assert found.bandwidth_hz == pytest.approx(1e7, rel=1e-9)
