"""Build one replication of a cell (N UEs, a shared uplink, an edge server) and run it.

Random streams (see :mod:`gocfdr_des.rng`) are addressed by replication and component, never
by scheme or sweep point, so every scheme and every point of a sweep sees the same
placements, shadowing, fading, fault times and camera phases in replication ``r``. Stage
costs come from one stream per UE too, but they are drawn frame by frame, so a scheme or a
bandwidth that processes other frames sees other draws for the detecting frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import simpy

from gocfdr_des.channel.shared_link import SharedLink
from gocfdr_des.offloading.scheme_costs import DetectionModel
from gocfdr_des.rng import stream
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.sim.frames import Fault
from gocfdr_des.sim.gpu_pool import GpuPool
from gocfdr_des.sim.ue import CameraTiming, UEPipeline
from gocfdr_des.sim.wiring import UEStreams, camera_phase_s, wire_network


def ue_distances_m(spec: ScenarioSpec, replication: int) -> list[float]:
    """UE-to-edge distances: the cell's list, a uniform placement in the hall, or the link's."""
    cell = spec.cell
    if cell.distances_m is not None:
        return list(cell.distances_m)
    if cell.placement is None:
        return [spec.channel.uplink.distance_m] * cell.ues
    place = cell.placement
    rng = stream(spec.seed, "rep", replication, "placement")
    width, depth = place.hall_m
    edge_x, edge_y = place.edge_at_m or (width / 2, depth / 2)
    xy = rng.uniform((0.0, 0.0), (width, depth), size=(cell.ues, 2))
    planar = np.hypot(xy[:, 0] - edge_x, xy[:, 1] - edge_y)
    distances = np.sqrt(planar**2 + place.height_difference_m**2)
    return [float(max(d, place.min_distance_m)) for d in distances]


def fault_schedule(spec: ScenarioSpec, ue: int, replication: int) -> list[Fault]:
    """Fault times and levels of one UE in one replication."""
    faults = spec.cell.faults
    rng = stream(spec.seed, "rep", replication, "ue", ue, "faults")
    if faults.process == "single":
        times = [spec.simulation.fault_time_s + rng.uniform(0.0, spec.simulation.fault_spread_s)]
    elif faults.process == "schedule":
        times = sorted(faults.times_s or [])
    else:
        assert faults.rate_hz is not None
        expected = faults.rate_hz * spec.cell.duration_s
        count = int(expected + 10 * math.sqrt(expected) + 10)
        gaps = rng.exponential(1.0 / faults.rate_hz, size=count)
        arrivals = np.cumsum(gaps)
        times = [float(t) for t in arrivals if t < spec.cell.duration_s]
    levels = rng.random(len(times)) < faults.motion_fraction
    return [
        Fault(ue, i, t, "motion" if motion else "task")
        for i, (t, motion) in enumerate(zip(times, levels, strict=True))
    ]


@dataclass
class CellRun:
    """A built cell: its environment, link, edge server and UE pipelines."""

    env: simpy.Environment
    link: SharedLink
    edge: GpuPool
    ues: list[UEPipeline]
    faults: list[Fault]
    distances_m: list[float]
    stop_s: float
    all_detected: simpy.Event

    def run(self) -> None:
        self.env.run(
            until=simpy.AnyOf(self.env, [self.all_detected, self.env.timeout(self.stop_s)])
        )

    @property
    def undetected(self) -> list[Fault]:
        return [f for f in self.faults if f.frame is None]


def build_cell(
    spec: ScenarioSpec,
    scheme: str,
    replication: int = 0,
    *,
    record_frames: bool = True,
    faults_enabled: bool = True,
    camera_stop_s: float | None = None,
    every_frame_faulty: bool = False,
) -> CellRun:
    """Wire one replication of ``spec`` running ``scheme`` at every UE."""
    env = simpy.Environment()
    distances = ue_distances_m(spec, replication)
    net = wire_network(
        env, spec, replication, distances, spec.hardware.edge.servers, downlink=False
    )
    steps = DetectionModel(spec).costed_steps(scheme)
    period_s = 1.0 / spec.camera.fps_hz
    all_faults: list[Fault] = []
    detected_count = [0]
    all_detected = env.event()

    def on_detect(_fault: Fault) -> None:
        detected_count[0] += 1
        if detected_count[0] == len(all_faults) and not all_detected.triggered:
            all_detected.succeed()

    sim = spec.simulation
    ues = []
    for ue in range(len(distances)):
        streams = UEStreams.named(spec, replication, ue)
        phase_s = camera_phase_s(spec, period_s, streams.camera)
        faults = fault_schedule(spec, ue, replication) if faults_enabled else []
        all_faults.extend(faults)
        camera = CameraTiming(
            period_s,
            spec.camera.first_capture_s + phase_s,
            spec.camera.jitter_s,
            spec.camera.trigger,
        )
        ues.append(
            net.pipeline(
                ue,
                steps,
                camera,
                streams,
                faults,
                edge_priority=spec.cell.edge_queue == "priority",
                record_frames=record_frames,
                on_detect=on_detect,
                every_frame_faulty=every_frame_faulty,
            )
        )
    last_fault_s = max((f.time_s for f in all_faults), default=0.0)
    stop_s = camera_stop_s if camera_stop_s is not None else last_fault_s + sim.horizon_s
    for pipeline in ues:
        env.process(pipeline.run_camera(stop_s))
    if not all_faults:
        all_detected = env.event()  # never fires: run to stop_s
    return CellRun(env, net.uplink, net.gpus, ues, all_faults, distances, stop_s, all_detected)
