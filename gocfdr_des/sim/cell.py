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

from gocfdr_des.channel.bandwidth_profile import BandwidthProfile
from gocfdr_des.channel.block_fading import BlockFadingGains
from gocfdr_des.channel.budget import LinkBudget, link_budget
from gocfdr_des.channel.pathloss import shadow_fading_sigma_db
from gocfdr_des.channel.shared_link import Radio, SharedLink
from gocfdr_des.offloading.scheme_costs import DetectionModel
from gocfdr_des.rng import stream
from gocfdr_des.scenario.schema import LinkConfig, ScenarioSpec
from gocfdr_des.sim.frames import Fault
from gocfdr_des.sim.gpu_pool import GpuPool
from gocfdr_des.sim.ue import Admission, CameraTiming, UEPipeline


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


def bandwidth_profile(link: LinkConfig, spec: ScenarioSpec, replication: int) -> BandwidthProfile:
    config = link.bandwidth_profile
    if config is None:
        return BandwidthProfile.constant(link.bandwidth_hz)
    if config.steps is not None:
        return BandwidthProfile(tuple(config.steps.times_s), tuple(config.steps.values_hz))
    walk = config.random_walk
    assert walk is not None
    return BandwidthProfile.random_walk(
        start_hz=link.bandwidth_hz,
        step_s=walk.step_s,
        duration_s=spec.cell.duration_s + spec.simulation.horizon_s,
        sigma_db=walk.sigma_db,
        low_hz=walk.low_hz,
        high_hz=walk.high_hz,
        rng=stream(spec.seed, "rep", replication, "bandwidth_walk"),
    )


def shared_link(
    env: simpy.Environment, link: LinkConfig, spec: ScenarioSpec, replication: int, name: str
) -> SharedLink:
    """The link of ``link``'s section (uplink or downlink) as a shared fluid server."""
    return SharedLink(
        env,
        bandwidth_profile(link, spec, replication),
        name=name,
        access=link.access,
        rate_mode=link.rate_mode,
        target_spectral_efficiency=link.target_spectral_efficiency,
    )


def ue_radio(link: LinkConfig, budget: LinkBudget, spec: ScenarioSpec, ue: int, rep: int) -> Radio:
    """UE ``ue``'s transmitter in replication ``rep``: its shadowing draw and block-fading
    gains from its own named streams."""
    shadow_db = 0.0
    if link.shadowing:
        sigma = shadow_fading_sigma_db(link.path_loss)
        shadow_db = float(stream(spec.seed, "rep", rep, "ue", ue, "shadowing").normal(0.0, sigma))
    gains = None
    if link.fading.mode == "block":
        gains = BlockFadingGains(
            budget.fading,
            link.fading.coherence_time_s,
            stream(spec.seed, "rep", rep, "ue", ue, "uplink_fading"),
        )
    return Radio(f"ue{ue}", budget, shadowing_db=-shadow_db, gains=gains)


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
    uplink = spec.channel.uplink
    link = shared_link(env, uplink, spec, replication, "uplink")
    edge = GpuPool(env, spec.hardware.edge.servers)
    steps = DetectionModel(spec).costed_steps(scheme)
    period_s = 1.0 / spec.camera.fps_hz
    distances = ue_distances_m(spec, replication)
    all_faults: list[Fault] = []
    detected_count = [0]
    all_detected = env.event()

    def on_detect(_fault: Fault) -> None:
        detected_count[0] += 1
        if detected_count[0] == len(all_faults) and not all_detected.triggered:
            all_detected.succeed()

    sim = spec.simulation
    ues = []
    for ue, distance_m in enumerate(distances):
        budget = link_budget(uplink.model_copy(update={"distance_m": distance_m}))
        camera_rng = stream(spec.seed, "rep", replication, "ue", ue, "camera")
        phase_s = camera_rng.uniform(0.0, period_s) if spec.camera.random_phase else 0.0
        faults = fault_schedule(spec, ue, replication) if faults_enabled else []
        all_faults.extend(faults)
        ues.append(
            UEPipeline(
                env,
                ue,
                steps,
                link=link,
                radio=ue_radio(uplink, budget, spec, ue, replication),
                edge=edge,
                camera=CameraTiming(
                    period_s,
                    spec.camera.first_capture_s + phase_s,
                    spec.camera.jitter_s,
                    spec.camera.trigger,
                ),
                admission=Admission(sim.frame_policy, sim.queue_capacity, sim.max_in_flight),
                faults=faults,
                cost_rng=stream(spec.seed, "rep", replication, "ue", ue, "stage_costs"),
                camera_rng=camera_rng,
                ue_servers=spec.hardware.ue.servers,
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
    return CellRun(env, link, edge, ues, all_faults, distances, stop_s, all_detected)
