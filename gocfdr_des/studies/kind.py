"""What a study kind is: the few functions the one run skeleton asks of each kind."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from gocfdr_des.scenario.loader import Scenario
from gocfdr_des.studies.executors import Task


@dataclass(frozen=True)
class StudyKind:
    """One kind of study, as registered in :data:`gocfdr_des.studies.registry.STUDY_KINDS`.

    ``section`` is the scenario section that declares the kind (``None``: the kind of a
    scenario without a study section; :data:`gocfdr_des.studies.registry.STUDY_SECTIONS`
    orders the sections, outermost first);
    ``tasks(scenario, out_dir)`` lists the point tasks in the order they should run;
    ``point(payload)`` simulates one point into tidy rows (it runs in the workers);
    ``tables(scenario, rows, points)`` turns the rows of every point (in point order) and
    the sweep-points table into the run's result object; ``write(scenario, result, out)``
    writes the kind's tables and side files; ``report(out)`` rebuilds the report from the
    saved files only and returns its path.
    """

    name: str
    section: str | None
    tasks: Callable[[Scenario, Path | None], list[Task]]
    point: Callable[[Any], pd.DataFrame]
    tables: Callable[[Scenario, pd.DataFrame, pd.DataFrame], Any]
    write: Callable[[Scenario, Any, Path], None]
    report: Callable[[Path], Path]
    task_unit: str = "point"
    """What one task of ``tasks`` is, for the progress bar."""


@dataclass
class TablesResult:
    """The named tables of a run (``summary`` among them) and where they were written."""

    tables: dict[str, pd.DataFrame]
    out_dir: Path | None = None

    @property
    def summary(self) -> pd.DataFrame:
        return self.tables["summary"]


@dataclass
class FdrRunResult(TablesResult):
    """Tables of an FDR run: ``summary``, ``breakdown``, ``calls``, ``faults``, ``trace``,
    ``comparison``."""

    @property
    def breakdown(self) -> pd.DataFrame:
        return self.tables["breakdown"]


@dataclass
class CosimRunResult(TablesResult):
    """Tables of a co-simulation run: ``episodes``, ``stages``, ``summary``,
    ``reconciliation``."""

    @property
    def episodes(self) -> pd.DataFrame:
        return self.tables["episodes"]

    @property
    def breakdown(self) -> pd.DataFrame:
        """The episodes: the co-simulation's rows, one per episode."""
        return self.episodes


@dataclass
class SensitivityRunResult(TablesResult):
    """Tables of a sensitivity analysis: the evaluations, the sensitivity table, the
    outputs' summary and the inputs."""
