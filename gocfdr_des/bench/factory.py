"""Factory benchmark: the cost of coupling many robot cells on one clock.

A factory of ``cells`` GoC cells (:mod:`gocfdr_des.cosim.factory`) runs on one core, and
the same cells (same tasks, initial states, faults and streams) run alone, one episode
and one network each, side by side in this process. The target is on the ratio of the
factory's wall time to the alone runs' summed wall time: what one shared clock, shared
links and a shared edge cost beyond the cells' own physics. Model build is included on
both sides (one world per cell either way); a 3-cell factory runs first, so that the
scenes' compiles and the framework's cost tables are made before either side is timed,
and the two sides then alternate, best of ``repeats`` each.
"""

from __future__ import annotations

import time
from pathlib import Path

from gocfdr_des.bench.cosim import _one_core, _verdict
from gocfdr_des.bench.load import load_average
from gocfdr_des.scenario.loader import load_scenario

TARGET_COUPLING_RATIO = 1.25
"""Factory wall time over the summed wall time of its cells run alone, at most."""


def _alone_s(spec, replication: int) -> tuple[float, float]:
    """Each cell of the factory run alone: summed wall time and summed simulated time."""
    from gocfdr_des.cosim.episode_config import EpisodeConfig
    from gocfdr_des.cosim.episode_draws import episode_draws, framework_plan_for
    from gocfdr_des.cosim.factory import cell_spec
    from gocfdr_des.cosim.simpy_episode import CosimEpisode

    assert spec.fdr is not None and spec.cosim is not None and spec.cosim.factory is not None
    wall_s = sim_s = 0.0
    for c in range(spec.cosim.factory.cells):
        alone = cell_spec(spec, c)
        start = time.perf_counter()
        draws = episode_draws(alone, replication, c)
        assert draws.fault_kind is not None
        plan = framework_plan_for(alone, draws.fault_kind)
        episode = CosimEpisode(EpisodeConfig.from_spec(alone), plan, draws)
        result = episode.run()
        wall_s += time.perf_counter() - start
        sim_s += result.sim_time_s
    return wall_s, sim_s


def _factory_s(spec, replication: int) -> tuple[float, float]:
    """The factory on one clock: wall time and summed simulated time of its cells."""
    from gocfdr_des.cosim.factory import FactoryEpisode

    start = time.perf_counter()
    results = FactoryEpisode(spec, replication).run()
    return time.perf_counter() - start, sum(r.sim_time_s for r in results)


def factory_benchmark(
    scenario: Path, cells: int = 16, replication: int = 0, repeats: int = 2
) -> str:
    """The ``cells``-cell GoC factory against its cells alone, one core."""
    overrides = ["fdr.framework=goc"]
    spec = load_scenario(scenario, [f"cosim.factory.cells={cells}", *overrides]).spec
    warm = load_scenario(scenario, [f"cosim.factory.cells={min(cells, 3)}", *overrides]).spec
    coupled, alone = [], []
    with _one_core() as pinned:
        _factory_s(warm, replication)  # compiles and cost tables, untimed
        for _ in range(repeats):
            coupled.append(_factory_s(spec, replication))
            alone.append(_alone_s(spec, replication))
    (coupled_s, coupled_sim_s), (alone_s, alone_sim_s) = min(coupled), min(alone)
    ratio = coupled_s / alone_s
    return "\n".join(
        [
            f"benchmark: factory of {cells} GoC cells on one clock against the same cells alone "
            f"({pinned}, replication {replication}, model build included, best of {repeats} "
            "alternating runs after an untimed 3-cell factory)",
            f"factory: {coupled_s:.1f} s wall for {coupled_sim_s:.0f} cell-seconds simulated "
            f"({coupled_sim_s / coupled_s:.1f}x real time per core); alone: {alone_s:.1f} s for "
            f"{alone_sim_s:.0f} cell-seconds ({alone_sim_s / alone_s:.1f}x)",
            f"coupling ratio (factory / summed alone): {ratio:.2f} (target <= "
            f"{TARGET_COUPLING_RATIO:g}: {_verdict(ratio <= TARGET_COUPLING_RATIO)})",
            f"({load_average()} at the end)",
        ]
    )
