"""One co-simulation sweep point: ``replications.count`` MuJoCo episodes of the point's
task under its framework, as tidy rows (``cosim_episode`` per run, ``cosim_stage`` for the
stages of every run).

Random streams per replication ``r`` (shared by every framework and point, so frameworks
meet the same initial states, fault kinds, fault times and fault effects):
``rep r / cosim / initial_state``, ``.../fault``, ``.../fault_effect``; every other kind of
the episode's draws has its own stream too (``.../camera``, ``.../stage_costs``,
``.../detection``, ``.../perception``, ``.../recovery_costs``, ``.../planner``,
``.../attempt``: :class:`~gocfdr_des.cosim.simpy_episode.EpisodeStreams`), like the DES.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from gocfdr_des.cosim.episode_draws import episode_draws, framework_plan_for
from gocfdr_des.results.records import StageRecord
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.vocabulary import fdr_category

if TYPE_CHECKING:
    from gocfdr_des.cosim.simpy_episode import EpisodeConfig
    from gocfdr_des.frameworks.plan import FrameworkPlan


STOP_CATEGORY = "stop"
"""Category of the stop command's stage rows: it is not part of any FDR category."""


@dataclass(frozen=True)
class CosimPayload:
    """One task of a co-simulation run: episodes ``first``..``stop - 1`` of sweep point
    ``index`` (all of them by default)."""

    index: int
    spec: ScenarioSpec
    media_dir: str | None = None  # write keyframes and a GIF of replication 0 here
    render: bool = False
    first: int = 0
    stop: int | None = None

    @property
    def replications(self) -> range:
        count = self.spec.replications.count
        return range(self.first, count if self.stop is None else min(self.stop, count))


EPISODE_FLOAT_COLUMNS = (
    "fault_at_s",
    "collision_s",
    "fdr_s",
    "visible_s",
    "detection_s",
    "stop_s",
    "execution_s",
    "sim_time_s",
    "request_s",
    "start_s",
    "end_s",
    "fault_s",
)
"""Columns of the episode and stage rows that are times in seconds, possibly missing: they
are stored as float64 whichever episodes a task holds (a task whose episodes all lack one
would otherwise give the column Python ``None`` objects, and the concatenated table would
depend on how the episodes were split into tasks)."""


def run_episode_row(
    spec: ScenarioSpec,
    replication: int,
    base: dict[str, Any],
    media_dir: str | None = None,
    *,
    config: EpisodeConfig | None = None,
    plans: Mapping[str, FrameworkPlan] | None = None,
    timing: dict[str, float] | None = None,
) -> tuple[dict[str, Any], list[dict]]:
    """One episode as its row and stage rows; ``config`` and the per-fault-kind ``plans``
    are the point's (built here when not given). Wall-clock figures are measurements of the
    machine, not results: they go into ``timing`` (``build_s``, ``wall_s``, ``step_s``,
    ``real_time_factor``) when one is given (the benchmarks), never into the row."""
    import mujoco

    from gocfdr_des.cosim.simpy_episode import CosimEpisode, EpisodeConfig
    from gocfdr_des.slm.registry import model_strategy

    fdr = spec.fdr
    assert spec.cosim is not None and fdr is not None
    config = config or EpisodeConfig.from_spec(spec)
    draws = episode_draws(spec, replication)
    kind = draws.fault_kind
    assert kind is not None
    plan = plans[kind] if plans is not None else framework_plan_for(spec, kind)
    strategy = model_strategy(spec, kind)
    wall0 = time.perf_counter()
    episode = CosimEpisode(config, plan, draws, record_media=bool(media_dir), strategy=strategy)
    built_s = time.perf_counter() - wall0
    step_timer = episode.world.data.timer[mujoco.mjtTimer.mjTIMER_STEP]
    step0_s = step_timer.duration
    result = episode.run()
    wall_s = time.perf_counter() - wall0
    if timing is not None:
        timing.update(
            build_s=built_s,
            wall_s=wall_s,
            real_time_factor=result.sim_time_s / max(wall_s - built_s, 1e-9),
            step_s=step_timer.duration - step0_s,  # inside mj_step (MuJoCo's own timer)
        )
    row = _episode_row(base, replication, draws, result, rendered=media_dir is not None)
    row.update(_component_columns(episode, timing))
    stages = _stage_rows(base, replication, result.timeline)
    if media_dir and episode.recorder is not None:
        _write_episode_media(episode.recorder, result.timeline, Path(media_dir), fdr, kind)
    return row, stages


def _episode_row(
    base: dict[str, Any], replication: int, draws: Any, result: Any, *, rendered: bool
) -> dict[str, Any]:
    """The episode's outcome: success, collision and the FDR times since the fault."""
    t = result.timeline

    def since_fault(value: float | None) -> float | None:
        return None if value is None or t.fault_s is None else value - t.fault_s

    return {
        **base,
        "kind": "cosim_episode",
        "replication": replication,
        "seed": draws.seed,
        "fault_kind": draws.fault_kind,
        "fault_at_s": draws.fault_time_s,
        "success": result.success,
        "reasons": "; ".join(result.reasons),
        "collision": t.collision_s is not None,
        "collision_s": since_fault(t.collision_s),  # first robot-human contact
        "detected": t.verdict_s is not None,
        "fdr_s": t.fdr_s,
        "visible_s": since_fault(t.visible_s),
        "detection_s": since_fault(t.verdict_s),
        "stop_s": since_fault(t.stop_arrival_s),
        "execution_s": t.execution_s,
        "rounds": t.rounds,
        "attempts": t.attempts,
        "false_alarms": result.false_alarms,
        "false_alarms_acted": result.false_alarms_acted,
        "false_alarm_halt_s": result.false_alarm_halt_s,
        "sim_time_s": result.sim_time_s,
        "frames_captured": result.frames_captured,
        "frames_processed": result.frames_processed,
        "proposal": t.proposals[-1] if t.proposals else "",
        "rendered": rendered,
    }


def _component_columns(episode: Any, timing: dict[str, float] | None) -> dict[str, Any]:
    """Columns of the optional components an episode ran with: the contours twin, the
    perception pipeline and a language model in the loop (none: no columns). Their wall
    times are measurements of this machine and go into ``timing`` only."""
    columns: dict[str, Any] = {}
    comparison = getattr(episode.recovery, "comparison", None)
    if comparison is not None:  # cosim.twin.geometry: contours (boxes: no columns)
        columns.update(
            twin_verifications=comparison.checks,
            twin_disagreements=comparison.disagreements,
            twin_missing_bodies=comparison.missing_bodies,
        )
    if episode.pipeline_graph:  # cosim.scene_graph.source: pipeline (physics: no columns)
        builder = episode.builder
        columns.update(pipeline_runs=builder.runs, pipeline_unknown_labels=builder.unknown_labels)
        if timing is not None:  # measured on this machine: the pipeline's wall time
            timing["pipeline_wall_s"] = sum(sum(t.values()) for t in builder.stage_times_s)
            timing["pipeline_runs"] = builder.runs
    log = getattr(episode.recovery, "log", None)
    if log is not None:  # a language model in the loop (gocfdr_des.slm.recovery)
        from gocfdr_des.slm.registry import in_loop_engine

        columns.update(
            model_engine=in_loop_engine(),
            model_calls=len(log.calls),
            model_invalid=log.invalid,
            model_teacher_fallbacks=log.fallbacks,
        )
        if timing is not None:  # measured on this machine, beside the modelled edge time
            timing["model_generation_s"] = log.generation_s
    return columns


def _stage_rows(base: dict[str, Any], replication: int, t: Any) -> list[dict[str, Any]]:
    """Every stage of the episode in the FDR DES's categories (Sec. III-E): the detecting
    frames' steps up to the verdict are detection; the stop command runs beside the
    recovery and has none of its own."""

    def stage_row(r: StageRecord, category: str) -> dict[str, Any]:
        return {
            **base,
            "kind": "cosim_stage",
            "replication": replication,
            "stage": r.stage,
            "resource": r.resource,
            "request_s": r.request_s,
            "start_s": r.start_s,
            "end_s": r.end_s,
            "fault_s": t.fault_s,
            "category": category,
        }

    stages = [stage_row(r, fdr_category(r.stage, before)) for r, before in t.frame_stages]
    stages += [
        stage_row(r, STOP_CATEGORY if r.stage == "stop_command" else fdr_category(r.stage, False))
        for r in t.stages
    ]
    return stages


#: the timeline's events a GIF and its keyframes mark
MEDIA_EVENTS = (
    "fault_s",
    "verdict_s",
    "stop_arrival_s",
    "recovery_start_s",
    "recovery_end_s",
    "collision_s",
)


def _write_episode_media(recorder: Any, t: Any, media_dir: Path, fdr: Any, kind: str) -> None:
    """The episode's keyframes and GIF, named by framework, task and fault kind."""
    from gocfdr_des.cosim.episode_media import write_media

    events = {k: getattr(t, k) for k in MEDIA_EVENTS}
    stem = f"{fdr.framework}_{fdr.task}_{kind}"
    write_media(recorder, events, media_dir, stem, f"{fdr.framework} | {fdr.task} | {kind}")


def run_factory_rows(
    spec: ScenarioSpec, replication: int, base: dict[str, Any]
) -> list[dict[str, Any]]:
    """One factory replication (``cosim.factory``): a row and stage rows per cell, with the
    cell's index, task and UE distance (:mod:`gocfdr_des.cosim.factory`)."""
    from gocfdr_des.cosim.factory import FactoryEpisode
    from gocfdr_des.slm.registry import model_strategy

    assert spec.fdr is not None and spec.cosim is not None and spec.cosim.factory is not None
    factory = FactoryEpisode(spec, replication, model_strategy)
    results = factory.run()
    serving = spec.fdr.serving
    shared = {
        "cells": spec.cosim.factory.cells,
        "edge_gpus": serving.gpus,
        "serving": serving.batching.mode,
        "deadline_s": spec.cosim.factory.deadline_s,
    }
    rows: list[dict[str, Any]] = []
    for cell, result in zip(factory.cells, results, strict=True):
        cell_base = {**base, **shared, "task": cell.task, "cell": cell.index}
        row = _episode_row(cell_base, replication, cell.episode.draws, result, rendered=False)
        row.update(_component_columns(cell.episode, None), ue_distance_m=cell.distance_m)
        rows.append(row)
        rows.extend(_stage_rows(cell_base, replication, result.timeline))
    return rows


def simulate_cosim_point(payload: CosimPayload) -> pd.DataFrame:
    """The payload's episodes of one point (all of them by default); the episode settings
    and per-fault-kind plans are built once per task, from the validated scenario."""
    from gocfdr_des.cosim.simpy_episode import EpisodeConfig

    spec = payload.spec
    fdr = spec.fdr
    assert fdr is not None and spec.cosim is not None
    base = {
        "point": payload.index,
        "framework": fdr.framework,
        "task": fdr.task,
        "level": spec.cosim.level,
        "variant": fdr.variant,
    }
    rows: list[dict[str, Any]] = []
    if spec.cosim.factory is not None:
        for replication in payload.replications:
            rows.extend(run_factory_rows(spec, replication, base))
        return _typed(pd.DataFrame(rows))
    config = EpisodeConfig.from_spec(spec)
    plans = {kind: framework_plan_for(spec, kind) for kind in spec.cosim.faults}
    for replication in payload.replications:
        media = payload.media_dir if payload.render and replication == 0 else None
        row, stages = run_episode_row(spec, replication, base, media, config=config, plans=plans)
        rows.append(row)
        rows.extend(stages)
    return _typed(pd.DataFrame(rows))


def _typed(frame: pd.DataFrame) -> pd.DataFrame:
    floats = [c for c in EPISODE_FLOAT_COLUMNS if c in frame.columns]
    return frame.astype(dict.fromkeys(floats, "float64"))
