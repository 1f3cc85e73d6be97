"""Every shipped scenario validates, runs, and reproduces its committed report: a run capped
to its first replications gives the committed rows of those replications (how closely:
``tests/committed_reports.py``, the reproducibility contract)."""

from __future__ import annotations

import pytest
from committed_reports import MODEL_IN_LOOP, check_reproduces

from helpers import shipped_scenarios


@pytest.mark.repro
@pytest.mark.parametrize(
    "path", sorted(set(shipped_scenarios()) - MODEL_IN_LOOP), ids=lambda p: p.stem
)
def test_shipped_scenario_reproduces_its_committed_report(path, tmp_path) -> None:
    check_reproduces(path, tmp_path)
