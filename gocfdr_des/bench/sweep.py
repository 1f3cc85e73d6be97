"""Sweep scaling: the wall time of one sweep on a process pool of 1 worker against 2 workers.

``gocfdr bench --only sweep`` runs it alone. Each of ``runs`` runs times the same sweep four
times back to back, 1, 2, 2 and 1 workers (2, 1, 1, 2 in every other run), and takes the
speed-up from the sums of each side: this machine's speed drifts by tens of percent within
a minute, and the mirrored order cancels a drift that is linear over the run instead of
charging it to one side. It prints the speed-up of every run next to the load average at
its end: the target is a speed-up of at least
:data:`TARGET_SPEEDUP` in *every* run. The machine's other tenants share its cores, so a
loaded run measures less than the pool can do; the load column says how busy it was.

Two figures say what the machine allowed: the share of the cores' time that was busy while
the 2 workers ran (a pool that keeps both cores busy shows close to 100 %), and, after each
run, the machine's own 2-process speed-up: plain Python arithmetic (:func:`spin`) on one
worker, then on two at once, in one pool. Where that reference falls below the target, no
pool could reach it in that moment.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from gocfdr_des.bench.load import busy_share, cpu_times, load_average
from gocfdr_des.scenario.loader import load_scenario

__all__ = [
    "SPIN_ITERATIONS",
    "SWEEP_OVERRIDES",
    "SWEEP_RUNS",
    "TARGET_SPEEDUP",
    "machine_speedup",
    "spin",
    "sweep_speedup_benchmark",
]

SWEEP_OVERRIDES = [
    "replications.count=200",
    "sweep.grid.channel.uplink.bandwidth={logspace: {start: 5 MHz, stop: 1 GHz, num: 16}}",
]
"""The benchmark's sweep: ``fading_sweep.yaml`` with 16 bandwidths x 200 replications."""

SWEEP_RUNS = 8
"""Runs of the 1-worker / 2-worker pair (the target holds in every run of 8)."""

TARGET_SPEEDUP = 1.8
"""2-worker speed-up over 1 worker that every run must reach."""

SPIN_ITERATIONS = 10_000_000
"""Iterations of :func:`spin` for the machine's 2-process reference (about 0.6 s a worker)."""


def spin(iterations: int) -> float:
    """Plain Python arithmetic for ``iterations`` rounds; returns its wall time in seconds."""
    start = time.perf_counter()
    total = 0
    for i in range(iterations):
        total += i * i
    return time.perf_counter() - start


def machine_speedup(iterations: int = SPIN_ITERATIONS) -> float:
    """The machine's own 2-process speed-up now: :func:`spin` on one worker of a 2-worker
    pool, then on both at once (the same work per worker), as one time over the other."""
    from gocfdr_des.studies.executors import local_pool

    def one() -> float:
        start = time.perf_counter()
        pool.submit(spin, iterations).result()
        return time.perf_counter() - start

    def both() -> float:
        start = time.perf_counter()
        list(pool.map(spin, [iterations, iterations]))
        return time.perf_counter() - start

    with local_pool(2) as pool:
        list(pool.map(spin, [1000, 1000]))  # both workers started
        one_s, both_s = one(), both()  # mirrored, as the sweep runs: 1, 2, 2, 1
        both_s += both()
        one_s += one()
    return 2 * one_s / both_s


def _wall_s(
    scenario_path: Path, overrides: list[str], executor: str, workers: int | None
) -> tuple[float, float | None]:
    """Wall time of one run, and the share of the cores' time busy meanwhile."""
    from gocfdr_des.studies.run import run

    scenario = load_scenario(scenario_path, overrides)
    before = cpu_times()
    start = time.perf_counter()
    run(scenario, None, progress=False, executor=executor, workers=workers)
    return time.perf_counter() - start, busy_share(before, cpu_times())


def _share(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.0%}"


def sweep_speedup_benchmark(
    scenario_path: Path, overrides: list[str], runs: int = SWEEP_RUNS
) -> str:
    """Speed-up of 2 workers over 1 in each of ``runs`` runs, against :data:`TARGET_SPEEDUP`."""
    if runs < 1:
        raise ValueError(f"runs must be at least 1, got {runs}")
    points = len(load_scenario(scenario_path, overrides).points)
    lines = [
        f"benchmark: sweep of {points} points ({Path(scenario_path).name}, "
        f"{' '.join(overrides)}), 1 worker against 2 workers, {runs} runs",
        f"in-process (serial executor)  wall "
        f"{_wall_s(scenario_path, overrides, 'serial', None)[0]:7.2f} s  ({load_average()})",
    ]
    speedups, machine = [], []
    for index in range(runs):
        order = (1, 2, 2, 1) if index % 2 == 0 else (2, 1, 1, 2)
        walls: dict[int, list[float]] = {1: [], 2: []}
        busy: list[float] = []
        for workers in order:
            wall_s, share = _wall_s(scenario_path, overrides, "processes", workers)
            walls[workers].append(wall_s)
            if workers == 2 and share is not None:
                busy.append(share)
        speedups.append(sum(walls[1]) / sum(walls[2]))
        machine.append(machine_speedup())
        one_s, two_s = (" + ".join(f"{w:.2f}" for w in walls[k]) for k in (1, 2))
        lines.append(
            f"run {index + 1}: 1 worker {one_s} s, 2 workers {two_s} s "
            f"(cores busy {_share(min(busy) if busy else None)}), speed-up "
            f"{speedups[-1]:.2f}x; machine's plain-Python 2-process speed-up "
            f"{machine[-1]:.2f}x  ({load_average()})"
        )
    verdict = "met" if min(speedups) >= TARGET_SPEEDUP else "missed"
    lines.append(
        f"speed-up min {min(speedups):.2f}x, median {statistics.median(speedups):.2f}x, "
        f"max {max(speedups):.2f}x; target >= {TARGET_SPEEDUP:g}x in every run: {verdict}"
    )
    below = sum(m < TARGET_SPEEDUP for m in machine)
    lines.append(
        f"machine's own 2-process speed-up: min {min(machine):.2f}x, median "
        f"{statistics.median(machine):.2f}x, max {max(machine):.2f}x "
        f"({below} of {runs} references below {TARGET_SPEEDUP:g}x)"
    )
    return "\n".join(lines)
