"""The shipped paper scenarios against the paper's published values (Table II, Sec. V-F).

The paper's numbers appear here (and in scenarios/paper/reference/) only; the model
computes its own from the scenario inputs.
"""

from __future__ import annotations

import pytest

from gocfdr_des.offloading.latency import detection_breakdown_s, detection_latency_s
from gocfdr_des.offloading.payloads import payloads
from gocfdr_des.offloading.thresholds import offloading_thresholds
from gocfdr_des.scenario import load_scenario

from helpers import PAPER_TABLE_II


@pytest.fixture(scope="module")
def table2(table2_path):
    return load_scenario(table2_path)


@pytest.mark.parametrize(("bandwidth_mhz", "scheme"), list(PAPER_TABLE_II))
def test_table2_cells_within_1p5_percent(table2, bandwidth_mhz: int, scheme: str) -> None:
    spec = table2.spec
    uplink_ms, end_to_end_ms = PAPER_TABLE_II[(bandwidth_mhz, scheme)]
    breakdown = detection_breakdown_s(spec, scheme, bandwidth_mhz * 1e6)
    if uplink_ms is None:
        assert breakdown["uplink"] * 1e3 < 1.0
    else:
        assert breakdown["uplink"] * 1e3 == pytest.approx(uplink_ms, rel=0.015)
    assert detection_latency_s(spec, scheme, bandwidth_mhz * 1e6) * 1e3 == pytest.approx(
        end_to_end_ms, rel=0.015
    )


def test_rgbd_thresholds_within_2_percent(table2) -> None:
    found = offloading_thresholds(table2.spec)
    assert found.b1_hz == pytest.approx(23.7e6, rel=0.02)
    assert found.b2_hz == pytest.approx(430.8e6, rel=0.02)


def test_rgbd_payload_is_computed_from_the_camera(table2) -> None:
    assert payloads(table2.spec).rgbd == 1920 * 1080 * (3 + 2)


def test_pointcloud_thresholds_near_paper(pointcloud_path) -> None:
    # The paper does not state its point-cloud size; ours (2x2-decimated depth, xyz float32)
    # lands within 10 % of its 12.2 / 220 MHz.
    found = offloading_thresholds(load_scenario(pointcloud_path).spec)
    assert found.b1_hz == pytest.approx(12.2e6, rel=0.10)
    assert found.b2_hz == pytest.approx(220e6, rel=0.10)
    assert found.b1_hz < found.b2_hz
