"""Co-simulation benchmark: real-time factor of the coupled SimPy + MuJoCo episode.

Runs GoC episodes of the two-arm tasks (scene graph at every admitted camera frame, 30 fps
camera) pinned to one core, and the bare physics layer of the same episodes (the nominal
plan stepped with no DES and no scene graph) side by side, so the ratio shows the cost of
the coupling. Model compilation is excluded.
"""

from __future__ import annotations

import os
import statistics
import time
from pathlib import Path

from gocfdr_des.scenario.loader import load_scenario


def _pin_one_core() -> str:
    try:
        core = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {core})
        return f"pinned to core {core}"
    except (AttributeError, OSError):  # not on Linux
        return "not pinned"


def _bare_physics_rtf(task: str, seed: int) -> float:
    from gocfdr_des.cosim.runner import PlanRunner
    from gocfdr_des.cosim.task.initial_state import make_world
    from gocfdr_des.cosim.task.plans import nominal_plan

    world = make_world(task, seed)
    runner = PlanRunner(world, nominal_plan(world, task))
    start = time.perf_counter()
    runner.run()
    return world.time_s / (time.perf_counter() - start)


def cosim_benchmark(scenario: Path, seeds: int = 3) -> str:
    from gocfdr_des.studies.cosim.point import run_episode_row

    pinned = _pin_one_core()
    loaded = load_scenario(scenario, ["replications.count=1"])
    lines = [
        f"benchmark: co-simulation real-time factor (simulated s / wall s, {pinned}, "
        "model build excluded)"
    ]
    for point in loaded.points:
        fdr = point.spec.fdr
        assert fdr is not None
        if fdr.framework != "goc" or fdr.task == "workpiece_sorting":
            continue
        coupled, bare = [], []
        for replication in range(seeds):
            timing: dict[str, float] = {}
            row, _ = run_episode_row(point.spec, replication, {"point": point.index}, timing=timing)
            coupled.append(timing["real_time_factor"])
            bare.append(_bare_physics_rtf(fdr.task, int(row["seed"])))
        lines.append(
            f"{fdr.task:20s} coupled GoC episode with faults: median "
            f"{statistics.median(coupled):5.1f}x "
            f"(min {min(coupled):5.1f}x); bare physics: median {statistics.median(bare):5.1f}x; "
            f"ratio {statistics.median(coupled) / statistics.median(bare):.2f} (target >= 20x)"
        )
    return "\n".join(lines)


def twin_benchmark(repeats: int = 50) -> str:
    """The digital twin's reconstruction and one path verification, per call (the paper
    calls both negligible: under 2 ms)."""
    import mujoco
    import numpy as np

    from gocfdr_des.cosim.task.initial_state import make_world
    from gocfdr_des.cosim.twin import DEFAULT_OBSTACLES, DigitalTwin, relevant_bodies

    world = make_world("workpiece_sorting", 0)
    body, _ = world.human_pose_m()
    world.set_human_pose(body, np.array([0.0, 0.1, 1.0]))
    mujoco.mj_forward(world.model, world.data)
    start = time.perf_counter()
    for _ in range(repeats):
        twin = DigitalTwin.from_world(world, relevant_bodies(world), DEFAULT_OBSTACLES)
    build_s = (time.perf_counter() - start) / repeats
    path = [np.array([-0.25, 0.0, 1.2]), np.array([0.25, 0.1, 1.2]), np.array([0.25, 0.1, 0.9])]
    start = time.perf_counter()
    for _ in range(4 * repeats):
        twin.verify("arm", path, np.array([-0.25, 0.1, 1.0]))
    verify_s = (time.perf_counter() - start) / (4 * repeats)
    return (
        f"benchmark: digital twin (workpiece_sorting, human hand in the path)\n"
        f"build {build_s * 1e3:.3f} ms, verify a 3-waypoint path {verify_s * 1e3:.3f} ms "
        f"(target < 2 ms each: {'met' if max(build_s, verify_s) < 2e-3 else 'missed'})"
    )
