"""The factory capacity table and line, on hand-made episode rows (closed forms)."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from gocfdr_des.studies.cosim.capacity import capacity_line, capacity_markdown, capacity_table


def _rows(cells: int, fdr: list[float | None], bandwidth_hz: float = 1e6) -> list[dict]:
    return [
        {
            "framework": "goc",
            "serving": "continuous",
            "edge_gpus": 4,
            "bandwidth_hz": bandwidth_hz,
            "cells": cells,
            "deadline_s": 30.0,
            "fault_kind": "object_drop",
            "fdr_s": value,
            "success": value is not None,
            "collision": False,
        }
        for value in fdr
    ]


def test_p95_counts_unrecovered_faults_as_misses() -> None:
    episodes = pd.DataFrame(_rows(1, [5.0] * 19 + [None]))
    (row,) = capacity_table(episodes).to_dict("records")
    assert row["fdr_p95_s"] == 5.0  # the 19th of 20 sorted values (inverted CDF)
    assert row["deadline_misses"] == 1 and row["miss_rate"] == pytest.approx(0.05)
    two = pd.DataFrame(_rows(1, [5.0] * 18 + [None, None]))
    assert math.isinf(capacity_table(two)["fdr_p95_s"].iloc[0])


def test_the_capacity_is_the_largest_factory_before_the_first_miss() -> None:
    episodes = pd.DataFrame(
        _rows(1, [10.0]) + _rows(4, [20.0]) + _rows(8, [40.0]) + _rows(16, [25.0])
    )
    line = capacity_line(capacity_table(episodes))
    assert line["capacity_cells"].tolist() == [4]  # 16 meets it again, but 8 does not
    assert not line["at_least"].iloc[0]
    assert "| goc | continuous | 4 | 1 | 4 |" in capacity_markdown(capacity_table(episodes), line)


def test_a_sweep_that_never_misses_reports_at_least_its_largest() -> None:
    episodes = pd.DataFrame(_rows(1, [10.0]) + _rows(16, [12.0]))
    line = capacity_line(capacity_table(episodes))
    assert line["capacity_cells"].tolist() == [16] and line["at_least"].all()
