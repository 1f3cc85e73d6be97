"""Benchmarks of the fading multi-UE cell and of the sweep at scale (``gocfdr bench``).

- Cell: the shipped ``factory_cell`` scenario's 8 UEs running ``local_motion`` with every
  frame on the fault path (4 UE stages, then a 0.49 MB edge-point upload over the shared,
  block-fading uplink), against a bare SimPy model of the same shape: 8 cameras with
  skip-while-busy admission, 8 UE resources, and a shared radio written the plain way, one
  FIFO transfer at a time with one ``timeout`` per coherence block. Events are counted
  from SimPy's event-id counter. The bare camera takes an event for every capture; the
  DES's skip camera counts the captures a busy pipeline drops without one
  (``UEPipeline.captures_without_event``), so the DES's events are also given with those
  captures added: the model events of both, like for like (before the skip camera, the DES
  scheduled them as SimPy events and the count was the same).
- Large sweep: the 100-point x 1000-replication fading sweep on every worker (the 1 vs 2
  worker speed-up is :mod:`gocfdr_des.bench.sweep`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Generator
from pathlib import Path

import numpy as np
import simpy

from gocfdr_des.bench.load import load_average
from gocfdr_des.channel.budget import LinkBudget, link_budget
from gocfdr_des.offloading.scheme_costs import DetectionModel
from gocfdr_des.rng import stream
from gocfdr_des.scenario.loader import load_scenario
from gocfdr_des.sim.cell import ue_distances_m
from gocfdr_des.sim.engine import simulate_throughput

SCHEME = "local_motion"
TARGET_EVENTS_RATIO = 0.8  # events/s of the DES at >= 0.8 of bare SimPy


def _events(env: simpy.Environment) -> int:
    return next(env._eid)  # SimPy numbers every scheduled event


def des_cell(spec, duration_s: float) -> tuple[int, int, int]:
    """SimPy events, processed frames and the captures counted without an event."""
    cell = simulate_throughput(spec, SCHEME, duration_s)
    settled = sum(p.captures_without_event for p in cell.ues)
    return _events(cell.env), sum(p.processed for p in cell.ues), settled


def bare_cell(spec, duration_s: float) -> tuple[int, int, int]:
    """Plain SimPy: per-block timeouts on a FIFO radio, 4 stages in one hold per frame."""
    env = simpy.Environment()
    model = DetectionModel(spec)
    steps = model.costed_steps(SCHEME)
    stage_costs = [c.duration_s for c in steps if not c.step.is_transfer]
    payload_bits = 8.0 * next(c.payload_bytes for c in steps if c.step.is_transfer)
    uplink = spec.channel.uplink
    coherence_s = uplink.fading.coherence_time_s
    bandwidth_hz = uplink.bandwidth_hz
    radio = simpy.Resource(env, capacity=1)
    period_s = 1.0 / spec.camera.fps_hz
    done = [0]
    distances = ue_distances_m(spec, 0)

    def ue_process(ue: int) -> None:
        budget: LinkBudget = link_budget(uplink.model_copy(update={"distance_m": distances[ue]}))
        snr = budget.snr_linear(bandwidth_hz)
        gains = stream(spec.seed, "bench", ue).exponential(1.0, size=1_000_000)
        device = simpy.Resource(env, capacity=1)
        busy = [False]

        def frame() -> Generator[simpy.Event, object, None]:
            with device.request() as grant:
                yield grant
                for cost in stage_costs:
                    yield env.timeout(cost)
            with radio.request() as grant:
                yield grant
                left = payload_bits
                while left > 0:
                    block = int(env.now / coherence_s + 1e-9)
                    rate = bandwidth_hz * math.log2(1 + snr * gains[block])
                    block_left_s = (block + 1) * coherence_s - env.now
                    if left / rate <= block_left_s:
                        yield env.timeout(left / rate)
                        break
                    yield env.timeout(block_left_s)
                    left -= rate * block_left_s
            busy[0] = False
            done[0] += 1

        def camera() -> Generator[simpy.Event, object, None]:
            phase = stream(spec.seed, "bench-phase", ue).uniform(0, period_s)
            index = 0
            while True:
                capture = phase + index * period_s
                if capture > duration_s:
                    return
                if capture > env.now:
                    yield env.timeout(capture - env.now)
                if not busy[0]:
                    busy[0] = True
                    env.process(frame())
                index += 1

        env.process(camera())

    for ue in range(len(distances)):
        ue_process(ue)
    env.run(until=duration_s)
    return _events(env), done[0], 0


def cell_benchmark(scenario_path: Path, duration_s: float = 120.0, repeats: int = 3) -> str:
    spec = load_scenario(scenario_path).points[0].spec
    best = {"des": math.inf, "bare": math.inf}
    counts = {}
    for _ in range(repeats):
        for name, fn in (("des", des_cell), ("bare", bare_cell)):
            start = time.perf_counter()
            counts[name] = fn(spec, duration_s)
            best[name] = min(best[name], time.perf_counter() - start)
    lines = [
        f"benchmark: fading multi-UE cell ({spec.cell.ues} UEs, {SCHEME} on every frame, "
        f"{spec.channel.uplink.bandwidth_hz / 1e6:g} MHz, coherence "
        f"{spec.channel.uplink.fading.coherence_time_s * 1e3:g} ms, {duration_s:g} s simulated, "
        f"best of {repeats})"
    ]
    rates = {}
    for name in ("des", "bare"):
        events, frames, settled = counts[name]
        model = events + settled
        rates[name] = (model / best[name], duration_s / best[name], events / best[name])
        bulk = f" + {settled} captures without one" if settled else ""
        lines.append(
            f"{'DES' if name == 'des' else 'bare SimPy':<10}  events {events:>9d}{bulk}  frames "
            f"{frames:>6d}  wall {best[name]:7.3f} s  {rates[name][0]:>10.0f} events/s  "
            f"{rates[name][1]:7.1f} simulated s per wall s"
        )
    ratio = rates["des"][0] / rates["bare"][0]
    verdict = "met" if ratio >= TARGET_EVENTS_RATIO else "missed"
    lines.append(
        f"ratio DES / bare: events/s {ratio:.3f} (model events: SimPy events and the captures "
        f"counted without one; target >= {TARGET_EVENTS_RATIO:g}: {verdict}), "
        f"SimPy events/s alone {rates['des'][2] / rates['bare'][2]:.3f}, "
        f"simulated time per wall second {rates['des'][1] / rates['bare'][1]:.3f}  "
        f"({load_average()})"
    )
    return "\n".join(lines)


def large_sweep_benchmark(scenario_path: Path, workers: int | None = None) -> str:
    from gocfdr_des.studies.run import run

    scenario = load_scenario(scenario_path)
    spec = scenario.spec
    start = time.perf_counter()
    result = run(scenario, None, progress=True, executor="processes", workers=workers)
    wall = time.perf_counter() - start
    runs = len(scenario.points) * spec.replications.count * len(spec.schemes)
    faults = int(result.summary.loc[result.summary["stage"] == "end_to_end", "samples"].sum())
    return "\n".join(
        [
            f"benchmark: {len(scenario.points)}-point x {spec.replications.count}-replication "
            f"fading sweep ({Path(scenario_path).name}, {len(spec.schemes)} schemes: "
            f"{runs} simulations, {faults} detected faults)",
            f"wall {wall:.1f} s on {workers or 'all'} worker(s): "
            f"{runs / wall:.0f} simulations/s, {np.round(wall / len(scenario.points), 2)} s/point",
        ]
    )
