"""A factory co-simulation: many robot cells on one SimPy clock, one radio cell, one edge.

Each cell is a whole co-simulated episode (:class:`~gocfdr_des.cosim.simpy_episode.CosimEpisode`):
its own MuJoCo world running one of the tasks, its robots, its human, its initial state and
fault (cell ``c``'s streams ``rep r / cell c / cosim / <name>``; cell 0's are the single-cell
episode's). All cells share the factory's network (:func:`~gocfdr_des.sim.wiring.wire_network`):

* one **uplink** and one **downlink**, shared by OFDMA or TDMA as in the FDR DES
  (:class:`~gocfdr_des.channel.shared_link.SharedLink`), the bandwidth walk drawn per
  replication;
* cell ``c``'s **UE** at its own floor position (:func:`cell_positions_m`), so its own path
  loss, and its own shadowing and fading streams (``rep r / ue c / ...``);
* one **edge server** (GPU pool and its serving mode, exclusive or continuous batching:
  :mod:`gocfdr_des.sim.edge_server`): every cell's detection stages, recovery rounds and
  constraint requests contend for it.

So one cell's recovery delays another's checks and recoveries. A cell whose task is done
holds its robot; its camera and checks go on (a factory keeps monitoring) until every
cell is done or the horizon is reached.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import simpy

from gocfdr_des.cosim.episode_config import EpisodeConfig
from gocfdr_des.cosim.episode_draws import episode_draws, framework_plan_for
from gocfdr_des.cosim.episode_timeline import CosimResult
from gocfdr_des.cosim.physics_recovery import PhysicsRecovery
from gocfdr_des.cosim.shared_cell import SharedCell
from gocfdr_des.cosim.simpy_episode import CosimEpisode
from gocfdr_des.errors import ScenarioError
from gocfdr_des.frameworks.plan import FrameworkPlan
from gocfdr_des.scenario.cosim_schema import FactoryConfig
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.sim.wiring import Network, wire_network

__all__ = [
    "FactoryCell",
    "FactoryEpisode",
    "cell_distances_m",
    "cell_positions_m",
    "cell_spec",
    "cell_task",
]


def cell_positions_m(cells: int, spacing_m: float) -> list[tuple[float, float]]:
    """Cell ``c``'s floor position (m, access point at the origin): the centres
    ``((i + 1/2) s, (j + 1/2) s)`` of a square grid of pitch ``s``, nearest first (ties by
    angle), so a larger factory adds farther cells and keeps every smaller one's places."""
    rings = math.ceil(math.sqrt(cells)) + 1
    centres = [
        ((i + 0.5) * spacing_m, (j + 0.5) * spacing_m)
        for i in range(-rings, rings)
        for j in range(-rings, rings)
    ]
    centres.sort(key=lambda p: (round(math.hypot(*p), 9), math.atan2(p[1], p[0])))
    return centres[:cells]


def cell_distances_m(factory: FactoryConfig) -> list[float]:
    """Each cell's UE to the access point: its floor distance and the height difference."""
    return [
        math.hypot(x, y, factory.height_difference_m)
        for x, y in cell_positions_m(factory.cells, factory.spacing_m)
    ]


def cell_task(spec: ScenarioSpec, cell: int) -> str:
    """The task of cell ``cell``: ``cosim.factory.tasks`` in turn, else ``fdr.task``."""
    assert spec.cosim is not None and spec.cosim.factory is not None and spec.fdr is not None
    tasks = spec.cosim.factory.tasks
    return tasks[cell % len(tasks)] if tasks else spec.fdr.task


def cell_spec(spec: ScenarioSpec, cell: int) -> ScenarioSpec:
    """The scenario of cell ``cell`` alone: the factory's, with the cell's task."""
    assert spec.fdr is not None
    task = cell_task(spec, cell)
    if task == spec.fdr.task:
        return spec
    return spec.model_copy(update={"fdr": spec.fdr.model_copy(update={"task": task})})


@dataclass(frozen=True)
class FactoryCell:
    """One cell of a factory replication: its index, task, UE distance and episode."""

    index: int
    task: str
    distance_m: float
    episode: CosimEpisode


StrategyFor = Callable[[ScenarioSpec, str], Callable[[CosimEpisode], PhysicsRecovery] | None]
"""A cell's recovery strategy factory from its scenario and fault kind (the study passes
:func:`gocfdr_des.slm.registry.model_strategy`: a language model in the loop where the
scenario puts one; None: the physics planners)."""


class FactoryEpisode:
    """Replication ``replication`` of a factory scenario (``cosim.factory``)."""

    def __init__(
        self, spec: ScenarioSpec, replication: int, strategy_for: StrategyFor | None = None
    ):
        cosim, fdr = spec.cosim, spec.fdr
        assert cosim is not None and fdr is not None
        factory = cosim.factory
        if factory is None:
            raise ScenarioError("a factory co-simulation needs cosim.factory", path="cosim")
        self.spec, self.horizon_s = spec, cosim.horizon_s
        self.env = simpy.Environment()
        distances = cell_distances_m(factory)
        self.network: Network = wire_network(
            self.env, spec, replication, distances, fdr.serving.gpus, downlink=True
        )
        configs: dict[str, EpisodeConfig] = {}
        plans: dict[tuple[str, str], FrameworkPlan] = {}
        self.cells: list[FactoryCell] = []
        for c, distance_m in enumerate(distances):
            task_spec = cell_spec(spec, c)
            task = task_spec.fdr.task  # type: ignore[union-attr]
            config = configs.get(task) or configs.setdefault(
                task, EpisodeConfig.from_spec(task_spec)
            )
            draws = episode_draws(task_spec, replication, c)
            kind = draws.fault_kind
            assert kind is not None
            plan = plans.get((task, kind)) or plans.setdefault(
                (task, kind), framework_plan_for(task_spec, kind)
            )
            episode = CosimEpisode(
                config,
                plan,
                draws,
                strategy=strategy_for(task_spec, kind) if strategy_for is not None else None,
                cell=SharedCell(self.env, self.network, c),
            )
            self.cells.append(FactoryCell(c, task, distance_m, episode))

    def run(self) -> list[CosimResult]:
        """Every cell to its end (or the horizon) on the one clock; their outcomes."""
        env = self.env
        for cell in self.cells:
            cell.episode.start()
        every = simpy.AllOf(env, [cell.episode.done for cell in self.cells])
        env.run(until=simpy.AnyOf(env, [every, env.timeout(self.horizon_s)]))
        return [cell.episode.result() for cell in self.cells]
