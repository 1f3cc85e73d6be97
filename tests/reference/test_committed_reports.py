"""The committed reproduction in reports/paper/ matches the paper and the current model."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from gocfdr_des.offloading.thresholds import offloading_thresholds
from gocfdr_des.scenario import load_scenario

from helpers import PAPER, PAPER_TABLE_II, REPO

#: results that depend on the numerical environment (make repro-check)
pytestmark = pytest.mark.repro

REPORTS = REPO / "reports" / "paper"


@pytest.fixture(scope="module")
def table2_breakdown() -> pd.DataFrame:
    return pd.read_csv(REPORTS / "table2_rgbd" / "breakdown.csv")


@pytest.mark.parametrize(("mhz", "scheme"), list(PAPER_TABLE_II))
def test_committed_table2_within_1p5_percent(table2_breakdown, mhz, scheme) -> None:
    rows = table2_breakdown[
        (table2_breakdown["bandwidth_hz"] == mhz * 1e6) & (table2_breakdown["scheme"] == scheme)
    ].set_index("stage")["latency_ms"]
    uplink, end_to_end = PAPER_TABLE_II[(mhz, scheme)]
    if uplink is None:
        assert rows["uplink"] < 1.0
    else:
        assert rows["uplink"] == pytest.approx(uplink, rel=0.015)
    assert rows["end_to_end"] == pytest.approx(end_to_end, rel=0.015)


def test_committed_thresholds_match_paper_and_model() -> None:
    committed = json.loads((REPORTS / "table2_rgbd" / "thresholds.json").read_text())
    assert committed["B1_hz"] == pytest.approx(23.7e6, rel=0.02)
    assert committed["B2_hz"] == pytest.approx(430.8e6, rel=0.02)
    for name in ("table2_rgbd", "offload_pointcloud"):
        committed = json.loads((REPORTS / name / "thresholds.json").read_text())
        fresh = offloading_thresholds(load_scenario(PAPER / f"{name}.yaml").spec)
        assert committed["B1_hz"] == pytest.approx(fresh.b1_hz, rel=1e-9), (
            "stale report: make reports"
        )
        assert committed["B2_hz"] == pytest.approx(fresh.b2_hz, rel=1e-9), (
            "stale report: make reports"
        )


def test_pointcloud_report_states_its_payload() -> None:
    report = (REPORTS / "offload_pointcloud" / "report.md").read_text()
    assert "point_cloud | 6,220,800" in report
    assert "B1" in report and "12.2 MHz" in report  # the paper column


def _committed_runs() -> list:
    return sorted(p.parent for p in (REPO / "reports").glob("*/*/manifest.json"))


@pytest.mark.parametrize("run_dir", _committed_runs(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_committed_report_is_of_the_current_scenario_and_code(run_dir) -> None:
    """A committed report is stale when its scenario file or the package changed since it was
    written: its manifest's config hash (every resolved point) and package version must be
    the current ones (regenerate with make reports)."""
    from gocfdr_des import __version__
    from gocfdr_des.results.provenance import config_hash

    manifest = json.loads((run_dir / "manifest.json").read_text())
    scenario = load_scenario(REPO / manifest["source"])
    assert manifest["config_hash"] == config_hash(scenario), f"stale {run_dir}: make reports"
    assert manifest["package_version"] == __version__, f"stale {run_dir}: make reports"
    assert not manifest.get("overrides"), f"{run_dir} was written with --set overrides"
