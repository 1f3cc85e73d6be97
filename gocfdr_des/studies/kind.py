"""What a study kind is: the few functions the one run skeleton asks of each kind."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from gocfdr_des.scenario.loader import Scenario
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.studies.executors import Task


@dataclass(frozen=True)
class StudyKind:
    """One kind of study, as registered in :data:`gocfdr_des.studies.registry.STUDY_KINDS`.

    ``matches(spec)`` recognises the kind's scenarios (exactly one kind matches a spec);
    ``tasks(scenario, out_dir)`` lists the point tasks in the order they should run;
    ``point(payload)`` simulates one point into tidy rows (it runs in the workers);
    ``tables(scenario, rows, points)`` turns the rows of every point (in point order) and
    the sweep-points table into the run's result object; ``write(scenario, result, out)``
    writes the kind's tables and side files; ``report(out)`` rebuilds the report from the
    saved files only and returns its path.
    """

    name: str
    matches: Callable[[ScenarioSpec], bool]
    tasks: Callable[[Scenario, Path | None], list[Task]]
    point: Callable[[Any], pd.DataFrame]
    tables: Callable[[Scenario, pd.DataFrame, pd.DataFrame], Any]
    write: Callable[[Scenario, Any, Path], None]
    report: Callable[[Path], Path]
    task_unit: str = "point"
    """What one task of ``tasks`` is, for the progress bar."""


@dataclass
class FdrRunResult:
    """Tables of an FDR run (``summary``, ``breakdown``, ``calls``, ``faults``, ``trace``,
    ``comparison``) or of a co-simulation run (``episodes``, ``stages``, ``summary``)."""

    tables: dict[str, pd.DataFrame]
    out_dir: Path | None = None

    @property
    def summary(self) -> pd.DataFrame:
        return self.tables["summary"]

    @property
    def breakdown(self) -> pd.DataFrame:
        return self.tables.get("breakdown", self.tables.get("episodes"))
