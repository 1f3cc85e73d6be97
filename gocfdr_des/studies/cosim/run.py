"""Run a scenario with a ``cosim`` section: every point's episodes in MuJoCo through the
sweep executors, then tables, plots, keyframes and the report (issue 5).

Outputs (``DIR``): ``breakdown.csv`` (tidy means: detection, stop, execution and
``end_to_end`` = FDR time, in ms), ``thresholds.json``, ``cosim_episodes.csv`` (one row
per episode), ``cosim_summary.csv``
(per point: success rate with a Wilson interval, collisions, FDR / detection / stop /
execution times with CIs, rounds, real-time factor), ``cosim_stages.csv``, ``media/``
(keyframes and a GIF per rendered episode), ``cosim_success_fdr.png`` and ``report.md``.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pandas as pd

from gocfdr_des.results import store
from gocfdr_des.results.point_store import PointStore, prepare_point_store
from gocfdr_des.scenario.loader import Scenario
from gocfdr_des.scenario.reference import load_reference
from gocfdr_des.studies.cosim.point import CosimPayload, simulate_cosim_point
from gocfdr_des.studies.executors import Task, run_tasks

EPISODES_CSV = "cosim_episodes.csv"
SUMMARY_CSV = "cosim_summary.csv"
STAGES_CSV = "cosim_stages.csv"
MEDIA_DIR = "media"


def _render_points(scenario: Scenario) -> set[int]:
    """Replication 0 of the first point of each framework (first task) is rendered."""
    count = scenario.spec.cosim.render.episodes if scenario.spec.cosim else 0
    chosen: dict[str, int] = {}
    for point in scenario.points:
        fdr = point.spec.fdr
        assert fdr is not None
        chosen.setdefault(f"{fdr.framework}/{fdr.variant}", point.index)
    return set(list(chosen.values())[: count * len(chosen)]) if count else set()


def run_cosim_scenario(
    scenario: Scenario,
    out_dir: str | Path | None,
    *,
    progress: bool,
    executor: str,
    workers: int | None,
    dask_address: str | None,
    resume: bool,
    manifest: dict[str, Any],
    points: pd.DataFrame,
) -> dict[str, pd.DataFrame]:
    from gocfdr_des.studies.cosim.tables import cosim_breakdown, cosim_summary
    from gocfdr_des.studies.fdr.run import _threshold_json

    spec = scenario.spec
    point_store = prepare_point_store(out_dir, manifest, resume)
    media = str(Path(out_dir) / MEDIA_DIR) if out_dir is not None else None
    rendered = _render_points(scenario) if media else set()
    tasks = [
        Task(
            p.index,
            f"point-{p.index:05d}",
            CosimPayload(p.index, p.spec, media, p.index in rendered),
        )
        for p in scenario.points
    ]
    chosen = "serial" if executor == "processes" and len(tasks) == 1 else executor
    frames = run_tasks(
        tasks,
        simulate_cosim_point,
        store=point_store,
        executor=chosen,
        workers=workers,
        dask_address=dask_address,
        resume=resume,
        progress=progress,
        desc=scenario.name,
    )
    rows = pd.concat(frames, ignore_index=True)
    episodes = rows[rows["kind"] == "cosim_episode"].dropna(axis=1, how="all")
    episodes = episodes.merge(points, on="point", how="left").reset_index(drop=True)
    stages = rows[rows["kind"] == "cosim_stage"].dropna(axis=1, how="all").reset_index(drop=True)
    tables = {
        "episodes": episodes,
        "stages": stages,
        "summary": cosim_summary(episodes, spec.statistics.confidence),
    }
    if out_dir is not None:
        out = Path(out_dir)
        runs = store.RunStore(out)
        runs.write_table(EPISODES_CSV, tables["episodes"])
        runs.write_table(SUMMARY_CSV, tables["summary"])
        runs.write_table(STAGES_CSV, tables["stages"])
        runs.write_table(store.BREAKDOWN_CSV, cosim_breakdown(tables["summary"], points))
        runs.write_json(store.THRESHOLDS_JSON, _threshold_json(scenario))
        runs.write_json(store.SCENARIO_JSON, spec.model_dump(mode="json", by_alias=True))
        if spec.report.reference:
            reference = load_reference(scenario.base_dir / spec.report.reference)
            runs.write_json(store.REFERENCE_JSON, reference.model_dump(mode="json"))
        manifest["finished_utc"] = datetime.now(UTC).isoformat(timespec="seconds")
        manifest["executor"] = chosen
        manifest["kind"] = "cosim"
        PointStore(out).write_manifest(manifest)
        from gocfdr_des.studies.cosim.report import write_cosim_reports

        write_cosim_reports(out)
    return tables
