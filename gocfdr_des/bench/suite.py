"""Every benchmark of reports/BENCHMARKS.md in one run (``gocfdr bench``), each ratio measured
side by side in the same process; ``gocfdr bench --only NAME ...`` runs the named ones."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence

from gocfdr_des.bench import cell, cosim, factory, pipeline, sweep
from gocfdr_des.scenario.shipped import shipped_scenario

SWEEP_OVERRIDES = sweep.SWEEP_OVERRIDES


def _benchmarks(simulated_s: float, repeats: int, sweep_runs: int) -> dict[str, Callable[[], str]]:
    """The benchmarks by name, in the order ``gocfdr bench`` runs them."""
    return {
        "pipeline": lambda: pipeline.run_benchmark(simulated_s=simulated_s, repeats=repeats),
        "cell": lambda: cell.cell_benchmark(
            shipped_scenario("examples/factory_cell.yaml"), repeats=repeats
        ),
        "sweep": lambda: sweep.sweep_speedup_benchmark(
            shipped_scenario("examples/fading_sweep.yaml"), SWEEP_OVERRIDES, runs=sweep_runs
        ),
        "cosim": lambda: cosim.cosim_benchmark(shipped_scenario("paper/cosim_task_level.yaml")),
        "twin": cosim.twin_benchmark,
        "factory": lambda: factory.factory_benchmark(
            shipped_scenario("paper/factory_capacity.yaml")
        ),
        "large": lambda: cell.large_sweep_benchmark(shipped_scenario("bench/fading_100x1000.yaml")),
        "slm": _slm_benchmark,
        "perception": _perception_benchmark,
    }


def _slm_benchmark() -> str:
    from gocfdr_des.bench.slm import slm_benchmark  # torch and transformers: only when asked

    return slm_benchmark()


def _perception_benchmark() -> str:
    from gocfdr_des.bench.perception import perception_benchmark  # torch: only when asked

    return perception_benchmark()


MAX_SIMULATED_S = 100_000.0
"""Simulated seconds a pipeline or cell benchmark may ask for (50x the default)."""
MAX_REPEATS = 100
"""Timed repeats per benchmark (the best counts; more only costs time)."""
MAX_SWEEP_RUNS = 1000
"""Sweep runs of the sweep benchmark."""

BENCHMARK_NAMES = (
    "pipeline",
    "cell",
    "sweep",
    "cosim",
    "twin",
    "factory",
    "large",
    "slm",
    "perception",
)
"""What ``--only`` accepts; ``large`` (minutes) runs only with ``--large`` or ``--only``,
``slm`` (the recovery SLM's LoRA steps/s and tokens/s) only with ``--slm`` or ``--only``,
``perception`` (the perception pipeline's stage times, renders frames) only with ``--only``."""


def iter_benchmarks(
    simulated_s: float,
    repeats: int,
    large: bool,
    only: Sequence[str] = (),
    sweep_runs: int = sweep.SWEEP_RUNS,
    slm: bool = False,
) -> Iterator[str]:
    """The report of every benchmark of BENCHMARKS.md (or of those named in ``only``), one
    at a time as each finishes, each ratio measured side by side."""
    benchmarks = _benchmarks(simulated_s, repeats, sweep_runs)
    unknown = [name for name in only if name not in benchmarks]
    if unknown:
        raise ValueError(
            f"unknown benchmark {', '.join(map(repr, unknown))}; expected one of "
            f"{', '.join(BENCHMARK_NAMES)}"
        )
    if only:
        names = [name for name in BENCHMARK_NAMES if name in only]
    else:
        optional = {"large": large, "slm": slm, "perception": False}
        names = [name for name in BENCHMARK_NAMES if optional.get(name, True)]
    for name in names:
        yield benchmarks[name]()
