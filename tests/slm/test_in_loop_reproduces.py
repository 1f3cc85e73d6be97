"""The shipped scenarios with the recovery SLM in the loop reproduce their committed
reports (the check of ``tests/scenarios/test_catalogue.py``, in a file of its own so that
the model's load runs beside the catalogue's other scenarios)."""

from __future__ import annotations

import pytest
from committed_reports import MODEL_IN_LOOP, check_reproduces


@pytest.mark.repro
@pytest.mark.parametrize("path", sorted(MODEL_IN_LOOP), ids=lambda p: p.stem)
def test_model_in_loop_scenario_reproduces_its_committed_report(path, tmp_path) -> None:
    check_reproduces(path, tmp_path)


def test_every_model_in_loop_scenario_is_checked() -> None:
    assert {p.stem for p in MODEL_IN_LOOP} == {"cosim_task_level_slm"}
