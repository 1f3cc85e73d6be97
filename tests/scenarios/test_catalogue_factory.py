"""The factory capacity study (one factory size, bandwidth and GPU count) reproduces its
committed report under the reproducibility contract (``tests/committed_reports.py``); a
file of its own, so that the check runs beside the rest of the catalogue."""

from __future__ import annotations

import pytest
from committed_reports import FACTORY, check_factory_reproduces


@pytest.mark.repro
@pytest.mark.parametrize("path", sorted(FACTORY), ids=lambda p: p.stem)
def test_the_factory_study_reproduces_its_committed_report(path, tmp_path) -> None:
    check_factory_reproduces(path, tmp_path)
