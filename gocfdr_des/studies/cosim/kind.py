"""The cosim study kind (MuJoCo co-simulation): its tasks, result tables and files.

Outputs: ``breakdown.csv`` (tidy means: detection, stop, execution and ``end_to_end`` =
FDR time, in ms), ``thresholds.json``, ``cosim_episodes.csv`` (one row per episode),
``cosim_summary.csv`` (per point: success rate with a Wilson interval, collisions, FDR /
detection / stop / execution times with CIs, rounds, real-time factor),
``cosim_stages.csv`` (with each row's FDR category), ``reconciliation.csv`` (the FDR DES of
the same points beside the co-simulation, category by category, with the causes),
``motion_durations/`` (the measured recovery-motion durations per
task, fault type and framework, with ``index.csv``: what ``fdr.recovery_motions`` reads;
not for a run with ``fdr.variant`` labels, whose motions have no key of their own),
``media/`` (keyframes and a GIF per rendered episode),
``cosim_success_fdr.png`` and ``report.md``.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from gocfdr_des.results import files
from gocfdr_des.results.store import RunStore
from gocfdr_des.scenario.loader import Scenario
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.studies import sweep
from gocfdr_des.studies.cosim.motions import has_variants, motion_samples, write_motion_files
from gocfdr_des.studies.cosim.point import CosimPayload, simulate_cosim_point
from gocfdr_des.studies.cosim.reconcile import cosim_categories, des_categories, reconcile
from gocfdr_des.studies.cosim.report import write_cosim_reports
from gocfdr_des.studies.cosim.tables import cosim_breakdown, cosim_summary
from gocfdr_des.studies.executors import Task
from gocfdr_des.studies.kind import CosimRunResult, StudyKind


def render_points(scenario: Scenario) -> set[int]:
    """Replication 0 of the first point of each framework (first task) is rendered."""
    count = scenario.spec.cosim.render.episodes if scenario.spec.cosim else 0
    chosen: dict[str, int] = {}
    for point in scenario.points:
        fdr = point.spec.fdr
        assert fdr is not None
        chosen.setdefault(f"{fdr.framework}/{fdr.variant}", point.index)
    return set(list(chosen.values())[: count * len(chosen)]) if count else set()


EPISODES_PER_TASK = 5
"""Episodes per pool task. A point's 25 episodes take 30-70 s on this machine, its
rendered episode alone 10-40 s; in tasks of 5 the two workers finish within a few seconds
of each other instead of one waiting out the last point."""


def tasks(scenario: Scenario, out_dir: Path | None) -> list[Task]:
    """Each point's episodes in tasks of :data:`EPISODES_PER_TASK` (keyed
    ``point-NNNNN-episodes-AAA-BBB``, indexed in point and episode order, so the rows come
    back as one task per point would give them); the tasks with a rendered episode (media
    under ``out_dir``) are submitted first, being the longest."""
    media = str(Path(out_dir) / files.MEDIA_DIR) if out_dir is not None else None
    rendered = render_points(scenario) if media else set()
    count = scenario.spec.replications.count
    found: list[Task] = []
    for point in scenario.points:
        # a factory replication is as many episodes as it has cells: one per task
        per_task = 1 if _factory(point.spec) else EPISODES_PER_TASK
        for first in range(0, count, per_task):
            stop = min(first + per_task, count)
            payload = CosimPayload(
                point.index, point.spec, media, point.index in rendered, first, stop
            )
            key = f"point-{point.index:05d}-episodes-{first:03d}-{stop - 1:03d}"
            found.append(Task(len(found), key, payload))
    return sorted(found, key=lambda t: not (t.payload.render and t.payload.first == 0))


def result_tables(scenario: Scenario, rows: pd.DataFrame, points: pd.DataFrame) -> CosimRunResult:
    """Episodes (with the point columns), stages and the per-point summary."""
    episodes = rows[rows["kind"] == "cosim_episode"].dropna(axis=1, how="all")
    episodes = episodes.merge(points, on="point", how="left").reset_index(drop=True)
    stages = rows[rows["kind"] == "cosim_stage"].dropna(axis=1, how="all").reset_index(drop=True)
    tables = {
        "episodes": episodes,
        "stages": stages,
        "summary": cosim_summary(episodes, scenario.spec.statistics.confidence),
    }
    if not _factory(scenario.spec):  # the DES has one cell per point: nothing to reconcile with
        tables["reconciliation"] = reconcile(
            des_categories(scenario), cosim_categories(episodes, stages)
        )
    return CosimRunResult(tables)


def _factory(spec: ScenarioSpec) -> bool:
    """Whether the scenario runs factories of many cells (``cosim.factory``)."""
    return spec.cosim is not None and spec.cosim.factory is not None


def write(scenario: Scenario, result: CosimRunResult, out_dir: Path) -> None:
    """Write the episode, summary, stage and breakdown tables and ``thresholds.json``."""
    runs = RunStore(out_dir)
    tables = result.tables
    runs.write_table(files.COSIM_EPISODES_CSV, tables["episodes"])
    runs.write_table(files.COSIM_SUMMARY_CSV, tables["summary"])
    runs.write_table(files.COSIM_STAGES_CSV, tables["stages"])
    breakdown = cosim_breakdown(tables["summary"], sweep.points_table(scenario))
    runs.write_table(files.BREAKDOWN_CSV, breakdown)
    runs.write_json(files.THRESHOLDS_JSON, sweep.base_thresholds(scenario))
    if "reconciliation" in tables:
        runs.write_table(files.RECONCILIATION_CSV, tables["reconciliation"])
    # a variant's motions have no file of their own; a factory's cells are not motion keys
    if not has_variants(tables["episodes"]) and not _factory(scenario.spec):
        samples = motion_samples(tables["episodes"], tables["stages"])
        write_motion_files(samples, runs.path(files.MOTION_DURATIONS_DIR), scenario.spec.name)


FACTORY_TASKS_PER_WORKER = 2
"""Factory replications per pool worker before a fresh one. The renderers of many cells'
worlds (the textual baseline's description camera, one GL context per cell) leave native
memory behind that a live worker never returns: about 75 MB per context on this machine's
Mesa, so a worker that ran a dozen 16-cell factories held 13 GB. A fresh worker every two
tasks bounds it."""


def _tasks_per_worker(scenario: Scenario) -> int | None:
    return FACTORY_TASKS_PER_WORKER if _factory(scenario.spec) else None


KIND = StudyKind(
    name="cosim",
    section="cosim",
    tasks=tasks,
    point=simulate_cosim_point,
    tables=result_tables,
    write=write,
    report=write_cosim_reports,
    task_unit="task",  # of EPISODES_PER_TASK episodes
    tasks_per_worker=_tasks_per_worker,
)
