"""A success-gap claim's sensitivity range from a sweep of one baseline input."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from gocfdr_des.reporting.claims_sweep import gap_span, swept_inputs
from gocfdr_des.reporting.claims_verdict import judge


def _summary() -> pd.DataFrame:
    rows = [("goc", "goc", "a", 1.0), ("goc", "goc", "b", 0.8)]
    for label, (ra, rb) in {
        "t 2 cm": (0.9, 0.8),
        "t 10 cm": (0.5, 0.6),
        "t 20 cm": (0.2, 0.1),
    }.items():
        rows += [("textual_constraint", label, "a", ra), ("textual_constraint", label, "b", rb)]
    table = pd.DataFrame(rows, columns=["framework", "variant", "task", "success_rate"])
    table["level"] = "task"
    return table


def _span(baseline: str = "textual_constraint"):
    """The largest-gap ("up to +36") span of ``baseline`` in :func:`_summary`."""
    return gap_span(
        _summary(),
        "task",
        baseline,
        max,
        paper=36.0,
        nominal="t 10 cm",
        run=Path("runs/sweep"),
        inputs="cosim.x",
    )


def test_the_span_runs_over_the_settings_with_the_claims_pick() -> None:
    entry = _span()
    assert entry is not None
    # per setting, the largest gap over tasks: 10, 50, 80 points
    assert (entry["range_low"], entry["range_high"]) == pytest.approx((10.0, 80.0))
    assert entry["output_nominal"] == pytest.approx(50.0)
    assert entry["closest_evaluated"] == entry["output_nominal"]
    assert entry["settings"] == "t 2 cm +10; t 10 cm +50; t 20 cm +80"
    assert _span("spatial_constraint") is None


def test_a_paper_value_inside_the_span_is_partly_with_the_settings_named() -> None:
    from gocfdr_des.reporting.claims import Claim

    entry = _span()
    claim = Claim(
        "cosim_paper: x",
        "Sec. V",
        "up to +36 pp",
        value=56.0,
        ci=(40.0, 70.0),
        paper_value=36.0,
        unit="pp",
        sensitivity=entry,
    )
    judge(claim)
    assert claim.verdict == "partly"
    assert "between settings of `cosim.x`" in claim.reason and "t 2 cm +10" in claim.reason


def test_the_swept_keys_leave_out_labels_frameworks_and_tasks() -> None:
    raw = {
        "sweep": {
            "grid": {"fdr.task": [1]},
            "zip": {"fdr.framework": [1], "cosim.x": [1], "fdr.variant": [1]},
        }
    }
    assert swept_inputs(raw) == "cosim.x"
