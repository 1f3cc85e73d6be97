"""The network of a cell, wired from the scenario: shared links, radios, edge GPUs, UE pipelines.

Used by the latency cell (:mod:`gocfdr_des.sim.cell`), the FDR DES (:mod:`gocfdr_des.sim.fdr`)
and the co-simulation (:mod:`gocfdr_des.cosim.simpy_episode`); they differ only in what they pass.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import simpy

from gocfdr_des.channel.bandwidth_profile import BandwidthProfile
from gocfdr_des.channel.block_fading import BlockFadingGains
from gocfdr_des.channel.budget import LinkBudget, link_budget
from gocfdr_des.channel.pathloss import shadow_fading_sigma_db
from gocfdr_des.channel.shared_link import Radio, SharedLink
from gocfdr_des.frameworks.plan import FrameworkPlan
from gocfdr_des.offloading.scheme_costs import CostedStep
from gocfdr_des.rng import stream
from gocfdr_des.scenario.schema import LinkConfig, ScenarioSpec
from gocfdr_des.sim.edge_server import EdgeServer, ServingMode
from gocfdr_des.sim.frames import Fault, Frame
from gocfdr_des.sim.gpu_pool import GpuPool
from gocfdr_des.sim.recovery import RecoveryProtocol
from gocfdr_des.sim.ue import Admission, CameraTiming, UEPipeline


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
    gains from its own named streams (``rep r / ue u / shadowing | uplink_fading``).

    The shadowing draw ``X ~ N(0, sigma_SF)`` dB (TR 38.901 Table 7.4.1-1) adds to the path
    loss, so it lowers the SNR by ``X`` dB: the radio's ``shadowing_db`` is ``-X``."""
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


@dataclass(frozen=True)
class UEStreams:
    """The random streams of one UE pipeline: stage costs, camera (phase, jitter), checks."""

    cost: np.random.Generator
    camera: np.random.Generator
    detection: np.random.Generator | None = None

    @classmethod
    def named(cls, spec: ScenarioSpec, replication: int, ue: int) -> UEStreams:
        """The DES's streams ``rep r / ue u / stage_costs | camera | detection``."""
        return cls(
            cost=stream(spec.seed, "rep", replication, "ue", ue, "stage_costs"),
            camera=stream(spec.seed, "rep", replication, "ue", ue, "camera"),
            detection=stream(spec.seed, "rep", replication, "ue", ue, "detection"),
        )


@dataclass
class Network:
    """A cell's shared links, edge GPUs and per-UE radios."""

    env: simpy.Environment
    spec: ScenarioSpec
    replication: int
    uplink: SharedLink
    downlink: SharedLink | None
    gpus: GpuPool
    up_radios: list[Radio]
    down_radios: list[Radio]
    server: EdgeServer  # the GPU pool and how it serves language-model requests

    def recovery_protocol(self, plan: FrameworkPlan, rng: np.random.Generator) -> RecoveryProtocol:
        """The cell's one recovery protocol on its edge GPUs and downlink (``rng``: the
        inference times)."""
        if self.downlink is None:
            raise ValueError("a recovery protocol needs the network wired with a downlink")
        return RecoveryProtocol(
            self.env,
            plan.recovery,
            self.server,
            self.downlink,
            self.down_radios,
            plan.stop_bytes,
            rng,
        )

    def pipeline(
        self,
        ue: int,
        steps: list[CostedStep],
        camera: CameraTiming,
        streams: UEStreams,
        faults: list[Fault],
        *,
        record_frames: bool = True,
        edge_priority: bool = False,
        every_frame_faulty: bool = False,
        on_detect: Callable[[Fault], None] | None = None,
        on_verdict: Callable[[Fault], None] | None = None,
        detection_probability: Callable[[Fault], float] | None = None,
        observe: Callable[[float], list[Fault]] | None = None,
        on_clear_check: Callable[[Frame], None] | None = None,
    ) -> UEPipeline:
        """UE ``ue``'s detection pipeline on this network."""
        sim = self.spec.simulation
        return UEPipeline(
            self.env,
            ue,
            steps,
            link=self.uplink,
            radio=self.up_radios[ue],
            edge=self.gpus,
            server=self.server,
            camera=camera,
            admission=Admission(sim.frame_policy, sim.queue_capacity, sim.max_in_flight),
            faults=faults,
            cost_rng=streams.cost,
            camera_rng=streams.camera,
            ue_servers=self.spec.hardware.ue.servers,
            edge_priority=edge_priority,
            record_frames=record_frames,
            on_detect=on_detect,
            every_frame_faulty=every_frame_faulty,
            detection_probability=detection_probability,
            detection_rng=streams.detection,
            on_verdict=on_verdict,
            observe=observe,
            on_clear_check=on_clear_check,
        )


def camera_phase_s(spec: ScenarioSpec, period_s: float, rng: np.random.Generator) -> float:
    """The camera's phase: uniform in one period where ``camera.random_phase`` is set."""
    return float(rng.uniform(0.0, period_s)) if spec.camera.random_phase else 0.0


def wire_network(
    env: simpy.Environment,
    spec: ScenarioSpec,
    replication: int,
    distances_m: Sequence[float | None],
    gpus: int,
    *,
    downlink: bool,
) -> Network:
    """The links, radios and GPU pool of a cell whose UE ``u`` is ``distances_m[u]`` from the
    edge (None: the link section's own ``distance_m``)."""
    up_cfg = spec.channel.uplink
    down_cfg = spec.channel.downlink or up_cfg

    def budget(cfg, distance_m):
        if distance_m is None:
            return link_budget(cfg)
        return link_budget(cfg.model_copy(update={"distance_m": distance_m}))

    uplink = shared_link(env, up_cfg, spec, replication, "uplink")
    down = shared_link(env, down_cfg, spec, replication, "downlink") if downlink else None
    pool = GpuPool(env, gpus)
    down_radios = []
    if downlink:
        down_radios = [
            Radio(f"edge->ue{ue}", budget(down_cfg, d)) for ue, d in enumerate(distances_m)
        ]
    up_radios = [
        ue_radio(up_cfg, budget(up_cfg, d), spec, ue, replication)
        for ue, d in enumerate(distances_m)
    ]
    mode = ServingMode()
    if spec.fdr is not None:
        mode = ServingMode.from_config(spec.fdr.serving.batching, spec.fdr.serving.stack)
    server = EdgeServer(env, pool, mode)
    return Network(env, spec, replication, uplink, down, pool, up_radios, down_radios, server)
