"""Hypothesis: detection latency never increases with bandwidth, for any valid link."""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

from gocfdr_des.offloading.latency import detection_latency_s
from gocfdr_des.scenario import load_scenario
from gocfdr_des.sim import simulate_detection

from helpers import PAPER

BASE = load_scenario(PAPER / "table2_rgbd.yaml").spec


def _variant(distance_m: float, tx_power_dbm: float, objects: int, noise_figure_db: float):
    uplink = BASE.channel.uplink.model_copy(
        update={
            "distance_m": distance_m,
            "tx_power_dbm": tx_power_dbm,
            "noise_figure_db": noise_figure_db,
        }
    )
    reps = BASE.representations.model_copy(
        update={
            "edge_points": BASE.representations.edge_points.model_copy(update={"objects": objects})
        }
    )
    return BASE.model_copy(
        update={
            "channel": BASE.channel.model_copy(update={"uplink": uplink}),
            "representations": reps,
        }
    )


links = dict(
    distance_m=st.floats(1.0, 600.0),
    tx_power_dbm=st.floats(-10.0, 40.0),
    objects=st.integers(1, 200),
    noise_figure_db=st.floats(0.0, 15.0),
    bandwidths=st.lists(st.floats(1e4, 1e11), min_size=2, max_size=12),
    scheme=st.sampled_from(["local_task", "local_motion", "edge"]),
)


@settings(max_examples=200, deadline=None)
@given(**links)
def test_analytic_latency_non_increasing_in_bandwidth(
    distance_m, tx_power_dbm, objects, noise_figure_db, bandwidths, scheme
) -> None:
    spec = _variant(distance_m, tx_power_dbm, objects, noise_figure_db)
    latencies = [detection_latency_s(spec, scheme, b) for b in sorted(bandwidths)]
    for slower, faster in itertools.pairwise(latencies):
        assert faster <= slower * (1 + 1e-12)


@settings(max_examples=25, deadline=None)
@given(
    distance_m=st.floats(1.0, 600.0),
    low=st.floats(1e6, 1e9),
    factor=st.floats(1.0, 100.0),
    scheme=st.sampled_from(["local_task", "local_motion", "edge"]),
)
def test_des_latency_non_increasing_in_bandwidth(distance_m, low, factor, scheme) -> None:
    spec = _variant(distance_m, 24.0, 30, 0.0)
    runs = []
    for bandwidth in (low, low * factor):
        uplink = spec.channel.uplink.model_copy(update={"bandwidth_hz": bandwidth})
        point = spec.model_copy(
            update={"channel": spec.channel.model_copy(update={"uplink": uplink})}
        )
        runs.append(simulate_detection(point, scheme).detection_latency_s)
    assert runs[1] <= runs[0] * (1 + 1e-12)
