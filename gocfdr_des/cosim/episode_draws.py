"""The draws of one co-simulation episode of a scenario point: its initial-state seed, fault
kind, fault time and named streams, and the framework plan for its fault kind. The study
kind, the SLM dataset and evaluation, and the profiler all take an episode's draws from
here, so the same replication is the same episode everywhere."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gocfdr_des.rng import stream
from gocfdr_des.scenario.schema import ScenarioSpec

if TYPE_CHECKING:
    from gocfdr_des.frameworks.plan import FrameworkPlan


@dataclass(frozen=True)
class EpisodeDraws:
    """What replication ``r`` draws: initial state, fault, and the episode's streams."""

    seed: int  # of the initial state
    fault_kind: str | None
    fault_time_s: float
    streams: EpisodeStreams
    replication: int = 0  # its channel streams (shadowing, fading, bandwidth walk)


@dataclass(frozen=True)
class EpisodeStreams:
    """The episode's named streams ``rep r / cosim / <name>``, one per kind of draw (cell
    ``c > 0`` of a factory: ``rep r / cell c / cosim / <name>``)."""

    camera: np.random.Generator  # phase and jitter
    stage_costs: np.random.Generator  # the checks' stage times
    detection: np.random.Generator  # a check flags a fault it shows
    perception: np.random.Generator  # the scene graph's perception noise
    recovery_costs: np.random.Generator  # the recovery rounds' inference times
    planner: np.random.Generator  # the recovery planner's proposals
    attempt: np.random.Generator  # whether an attempt's plan is usable
    fault_effect: np.random.Generator  # the fault's effects
    twin_depth: np.random.Generator  # the depth noise of the contours twin's frames
    description_depth: np.random.Generator  # the depth noise of the description's frames
    false_alarm: np.random.Generator  # the inference times of the false alarms' answers

    @classmethod
    def named(cls, seed: int, replication: int, cell: int = 0) -> EpisodeStreams:
        def named(name: str) -> np.random.Generator:
            return stream(seed, *_cell_path(replication, cell), "cosim", name)

        return cls(
            camera=named("camera"),
            stage_costs=named("stage_costs"),
            detection=named("detection"),
            perception=named("perception"),
            recovery_costs=named("recovery_costs"),
            planner=named("planner"),
            attempt=named("attempt"),
            fault_effect=named("fault_effect"),
            twin_depth=named("twin_depth"),
            description_depth=named("description_depth"),
            false_alarm=named("false_alarm"),
        )


def framework_plan_for(spec: ScenarioSpec, fault: str) -> FrameworkPlan:
    """The framework plan of the point for one fault kind."""
    from gocfdr_des.frameworks.registry import framework_plan

    assert spec.fdr is not None
    fdr = spec.fdr.model_copy(update={"fault": fault})
    return framework_plan(spec.model_copy(update={"fdr": fdr}))


def _cell_path(replication: int, cell: int) -> tuple[str | int, ...]:
    """The stream path of a replication's cell: cell 0 is the single-cell episode's."""
    return ("rep", replication) if cell == 0 else ("rep", replication, "cell", cell)


def episode_draws(spec: ScenarioSpec, replication: int, cell: int = 0) -> EpisodeDraws:
    """Initial-state seed, fault kind, fault time and streams of replication ``replication``
    (each kind of the episode's draws from its own ``rep r / cosim / <name>`` stream, see
    :class:`EpisodeStreams`); a factory's cell ``c > 0`` draws from
    ``rep r / cell c / cosim / <name>``, so its robot meets its own initial state and fault."""
    cosim = spec.cosim
    assert cosim is not None
    path = _cell_path(replication, cell)
    seed = int(stream(spec.seed, *path, "cosim", "initial_state").integers(2**31))
    draw = stream(spec.seed, *path, "cosim", "fault")
    kind = cosim.faults[int(draw.integers(len(cosim.faults)))]
    lo, hi = cosim.fault_window_s
    return EpisodeDraws(
        seed=seed,
        fault_kind=kind,
        fault_time_s=float(draw.uniform(lo, hi)),
        streams=EpisodeStreams.named(spec.seed, replication, cell),
        replication=replication,
    )
