"""The sensitivity report says whether its global design ranks the top two inputs apart."""

from __future__ import annotations

import pandas as pd

from gocfdr_des.studies.sensitivity.report import _ranking_lines


def _rows(mu: list[float], conf: list[float], method: str = "morris") -> pd.DataFrame:
    return pd.DataFrame(
        {
            "input": [f"x{i}" for i in range(len(mu))],
            "method": method,
            "mu_star": mu,
            "mu_star_conf": conf,
        }
    )


def test_separated_intervals_rank_and_overlapping_ones_do_not() -> None:
    (apart,) = _ranking_lines(_rows([10.0, 4.0, 1.0], [2.0, 1.0, 1.0]))
    assert apart.startswith("- The global design ranks the first apart") and "`x0`" in apart
    (tied,) = _ranking_lines(_rows([4.0, 10.0], [1.0, 7.0]))  # 10 +- 7 reaches down to 3
    assert "does not rank the first two apart" in tied
    assert tied.index("`x1`") < tied.index("`x0`")  # the larger mu* first


def test_nothing_to_rank_without_a_global_design_or_an_effect() -> None:
    assert _ranking_lines(_rows([0.0, 0.0], [0.0, 0.0])) == []
    assert _ranking_lines(pd.DataFrame({"input": ["a", "b"], "swing": [1.0, 2.0]})) == []
