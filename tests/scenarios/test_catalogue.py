"""Every shipped scenario validates, runs, and gives the same results for the same seed."""

from __future__ import annotations

import pandas as pd
import pytest

from gocfdr_des import load_scenario, run
from gocfdr_des.studies.run import FdrRunResult

from helpers import shipped_scenarios


@pytest.mark.parametrize("path", shipped_scenarios(), ids=lambda p: p.stem)
def test_shipped_scenario_runs_reproducibly(path, tmp_path) -> None:
    # replications are capped so CI stays fast; `make reports` runs the files as shipped
    scenario = load_scenario(path)
    limit = 1 if scenario.spec.cosim is not None else 4  # MuJoCo episodes cost seconds each
    cap = [] if scenario.spec.replications.count <= limit else [f"replications.count={limit}"]
    scenario = load_scenario(path, cap)
    # the same seed gives the same results on another executor and worker count
    first = run(scenario, tmp_path / "a", progress=False, executor="serial")
    if scenario.spec.cosim is not None:
        cap.append("cosim.render.episodes=0")  # the first run rendered the media already
    second = run(load_scenario(path, cap), tmp_path / "b", progress=False, workers=2)
    if isinstance(first, FdrRunResult):  # wall-clock columns are measurements, not results
        clock = ["wall_s", "build_s", "real_time_factor", "real_time_factor_median", "rendered"]
        for table in ("breakdown", "summary"):
            a, b = getattr(first, table), getattr(second, table)
            pd.testing.assert_frame_equal(
                a.drop(columns=clock, errors="ignore"), b.drop(columns=clock, errors="ignore")
            )
    else:
        pd.testing.assert_frame_equal(first.breakdown, second.breakdown)
        pd.testing.assert_frame_equal(first.summary, second.summary)
    assert (tmp_path / "a" / "report.md").is_file()
    if isinstance(first, FdrRunResult):
        trace = "trace" if "trace" in first.tables else "stages"
        pd.testing.assert_frame_equal(first.tables[trace], second.tables[trace])
        recovered = "recovered" if "recovered" in first.summary else "successes"
        assert first.summary[recovered].sum() > 0
        if scenario.spec.cosim is not None:  # keyframes and a GIF were rendered headless
            assert list((tmp_path / "a" / "media").glob("*.gif"))
            assert list((tmp_path / "a" / "media").glob("*_fault.png"))
        return
    pd.testing.assert_frame_equal(first.trace, second.trace)
    assert first.thresholds == second.thresholds
