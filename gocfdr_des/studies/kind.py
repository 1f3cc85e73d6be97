"""What a study kind is: the few functions the one run skeleton asks of each kind, and the
result types a run returns (each with a short ``repr`` and :meth:`ResultOverview.overview`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from gocfdr_des.reporting.tables import format_hz
from gocfdr_des.results import files
from gocfdr_des.results.store import read_json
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
    tasks_per_worker: Callable[[Scenario], int | None] = lambda _scenario: None
    """How many of the scenario's tasks one pool worker runs before a fresh one replaces it
    (None: the worker lives for the whole run)."""
    per_point: str | None = None
    """What each of a point's tasks stands for when a point runs as several tasks (the
    latency kind: one per ``scheme``), for :meth:`progress_label`."""

    def progress_label(self, scenario: Scenario, tasks: list[Task]) -> str:
        """The progress bar's description: the scenario and what the bar counts, e.g.
        ``table2_rgbd: 27 tasks (9 points x 3 schemes)``."""
        count, points = len(tasks), len(scenario.points)
        label = f"{scenario.name}: {_counted(count, self.task_unit)}"
        if self.per_point and points and count != points and count % points == 0:
            each = _counted(count // points, self.per_point)
            label += f" ({_counted(points, 'point')} x {each})"
        return label


def _counted(count: int, noun: str) -> str:
    """``1 point``, ``9 points``."""
    return f"{count} {noun}{'' if count == 1 else 's'}"


_OVERVIEW_WIDTH = 96
"""Longest line of :meth:`ResultOverview.overview` (the tables wrap between tables)."""


class ResultOverview:
    """What a run's result says of itself: a one-line ``repr`` and :meth:`overview`, a few
    lines (kind, points, output folder, B1/B2 where the run has thresholds, the tables and
    their shapes). :func:`gocfdr_des.studies.run.run` records the kind, scenario and point
    count (:meth:`record_run`); the tables are the result's DataFrames."""

    study_kind: str | None = None
    scenario_name: str | None = None
    point_count: int | None = None
    out_dir: Path | None = None

    def record_run(self, kind: str, scenario: str, points: int) -> None:
        """Note the study kind, scenario name and sweep point count of the run."""
        self.study_kind, self.scenario_name, self.point_count = kind, scenario, points

    def named_tables(self) -> dict[str, pd.DataFrame]:
        """The result's tables by name: its ``tables`` mapping, else its DataFrame fields."""
        tables = getattr(self, "tables", None)
        source = tables if isinstance(tables, dict) else vars(self)
        return {k: v for k, v in source.items() if isinstance(v, pd.DataFrame)}

    def threshold_values(self) -> dict[str, Any] | None:
        """The run's ``thresholds.json`` content (its ``thresholds``, else the file in its
        output folder), or None where it has none."""
        thresholds = getattr(self, "thresholds", None)
        if isinstance(thresholds, dict):
            return thresholds
        if self.out_dir is None:
            return None
        try:
            loaded = read_json(Path(self.out_dir) / files.THRESHOLDS_JSON, what="thresholds")
        except ValueError:  # a ScenarioError: no such file, or not one the tool wrote
            return None  # no such file, or not one the tool wrote
        return loaded if isinstance(loaded, dict) else None

    def threshold_lines(self) -> list[str]:
        """``thresholds: B1 ..., B2 ...`` where the run has thresholds (a kind whose runs
        have several configurations gives a line each)."""
        thresholds = self.threshold_values()
        if thresholds is None or not ("B1_hz" in thresholds or "B2_hz" in thresholds):
            return []
        b1, b2 = thresholds.get("B1_hz"), thresholds.get("B2_hz")
        return [f"thresholds: B1 {format_hz(b1)}, B2 {format_hz(b2)}"]

    def overview(self) -> str:
        """A few lines on the run: kind, points, output folder, B1/B2, tables with shapes."""
        head = type(self).__name__ + (f" of {self.scenario_name}" if self.scenario_name else "")
        lines = [head]
        if self.study_kind is not None:
            lines.append(f"  kind: {self.study_kind}")
        if self.point_count is not None:
            lines.append(f"  points: {self.point_count}")
        lines.append(f"  output folder: {self.out_dir if self.out_dir is not None else 'none'}")
        lines += [f"  {line}" for line in self.threshold_lines()]
        shapes = [f"{k} {v.shape[0]}x{v.shape[1]}" for k, v in self.named_tables().items()]
        lines.append("  tables (rows x columns):" + ("" if shapes else " none"))
        for shape in shapes:
            if len(lines[-1]) + len(shape) + 2 > _OVERVIEW_WIDTH:
                lines[-1] = lines[-1].removesuffix(",")
                lines.append("   ")
            lines[-1] += f" {shape},"
        lines[-1] = lines[-1].removesuffix(",")
        return "\n".join(lines)

    def __repr__(self) -> str:
        parts = [f"kind={self.study_kind!r}"] if self.study_kind is not None else []
        if self.scenario_name is not None:
            parts.append(f"scenario={self.scenario_name!r}")
        if self.point_count is not None:
            parts.append(f"points={self.point_count}")
        out = str(self.out_dir) if self.out_dir is not None else None
        parts += [f"out_dir={out!r}", f"tables=[{', '.join(self.named_tables())}]"]
        return f"{type(self).__name__}({', '.join(parts)})"


@dataclass(repr=False)
class TablesResult(ResultOverview):
    """The named tables of a run (``summary`` among them) and where they were written."""

    tables: dict[str, pd.DataFrame]
    out_dir: Path | None = None

    @property
    def summary(self) -> pd.DataFrame:
        """The ``summary`` table."""
        return self.tables["summary"]


@dataclass(repr=False)
class FdrRunResult(TablesResult):
    """Tables of an FDR run: ``summary``, ``breakdown``, ``calls``, ``faults``, ``trace``,
    ``comparison``."""

    @property
    def breakdown(self) -> pd.DataFrame:
        """The ``breakdown`` table (category means, tidy)."""
        return self.tables["breakdown"]


@dataclass(repr=False)
class CosimRunResult(TablesResult):
    """Tables of a co-simulation run: ``episodes``, ``stages``, ``summary``,
    ``reconciliation``."""

    @property
    def episodes(self) -> pd.DataFrame:
        """The ``episodes`` table, one row per episode."""
        return self.tables["episodes"]

    @property
    def breakdown(self) -> pd.DataFrame:
        """The episodes: the co-simulation's rows, one per episode."""
        return self.episodes


@dataclass(repr=False)
class SensitivityRunResult(TablesResult):
    """Tables of a sensitivity analysis: the evaluations, the sensitivity table, the
    outputs' summary and the inputs."""
