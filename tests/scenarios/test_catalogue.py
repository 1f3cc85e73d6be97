"""Every shipped scenario validates, runs, and reproduces its committed report: a run capped
to its first replications gives the committed rows of those replications (how closely:
``tests/committed_reports.py``, the reproducibility contract). The co-simulations are
checked in test_catalogue_cosim.py, test_catalogue_long_runs.py and
test_catalogue_factory.py, the model-in-the-loop
scenario in tests/slm/test_committed_adapter.py: files of their own, spread over the
workers."""

from __future__ import annotations

import pytest
from committed_reports import COSIM, FACTORY, LONG_RUNS, MODEL_IN_LOOP, check_reproduces

from helpers import shipped_scenarios


@pytest.mark.repro
@pytest.mark.parametrize(
    "path",
    sorted(set(shipped_scenarios()) - MODEL_IN_LOOP - COSIM - LONG_RUNS - FACTORY),
    ids=lambda p: p.stem,
)
def test_shipped_scenario_reproduces_its_committed_report(path, tmp_path) -> None:
    check_reproduces(path, tmp_path)


def test_every_shipped_scenario_is_checked_in_exactly_one_file() -> None:
    groups = [MODEL_IN_LOOP, COSIM, LONG_RUNS, FACTORY]
    assert sum(len(g) for g in groups) == len(set().union(*groups))
    assert {p.stem for p in COSIM} == {"cosim_motion_level", "cosim_task_level"}
    assert {p.stem for p in FACTORY} == {"factory_capacity"}
