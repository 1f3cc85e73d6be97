"""Every benchmark of reports/BENCHMARKS.md in one run (``gocfdr bench``), each ratio measured
side by side in the same process."""

from __future__ import annotations

from gocfdr_des.bench import cell, cosim, pipeline
from gocfdr_des.bench.scenarios import shipped_scenario

SWEEP_OVERRIDES = [
    "replications.count=200",
    "sweep.grid.channel.uplink.bandwidth={logspace: {start: 5 MHz, stop: 1 GHz, num: 16}}",
]


def run_all_benchmarks(
    simulated_s: float, repeats: int, large: bool, slm_model: bool = False
) -> str:
    """Every benchmark of BENCHMARKS.md, each ratio measured side by side."""
    parts = [
        pipeline.run_benchmark(simulated_s=simulated_s, repeats=repeats),
        cell.cell_benchmark(shipped_scenario("examples/factory_cell.yaml"), repeats=repeats),
        cell.sweep_speedup_benchmark(
            shipped_scenario("examples/fading_sweep.yaml"), SWEEP_OVERRIDES
        ),
    ]
    parts.append(cosim.cosim_benchmark(shipped_scenario("paper/cosim_task_level.yaml")))
    parts.append(cosim.twin_benchmark())
    if large:
        parts.append(cell.large_sweep_benchmark(shipped_scenario("bench/fading_100x1000.yaml")))
    if slm_model:
        from gocfdr_des.bench.slm import slm_benchmark

        parts.append(slm_benchmark())
    return "\n\n".join(parts)
