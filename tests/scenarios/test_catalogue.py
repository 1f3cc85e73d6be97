"""Every shipped scenario validates, runs, and gives the same results for the same seed."""

from __future__ import annotations

import pandas as pd
import pytest

from gocfdr_des import load_scenario, run

from helpers import shipped_scenarios


@pytest.mark.parametrize("path", shipped_scenarios(), ids=lambda p: p.stem)
def test_shipped_scenario_runs_reproducibly(path, tmp_path) -> None:
    scenario = load_scenario(path)
    first = run(scenario, tmp_path / "a", progress=False)
    second = run(load_scenario(path), tmp_path / "b", progress=False)
    pd.testing.assert_frame_equal(first.breakdown, second.breakdown)
    pd.testing.assert_frame_equal(first.trace, second.trace)
    assert first.thresholds == second.thresholds
    assert (tmp_path / "a" / "report.md").is_file()
