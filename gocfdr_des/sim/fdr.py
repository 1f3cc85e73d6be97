"""One replication of an FDR cell: detection checks, recovery, execution (paper Sec. III-E).

Each UE runs the framework's checks (:class:`~gocfdr_des.sim.ue.UEPipeline`, at the
framework's check period). A flagged fault sends a stop command on the downlink (off the
critical path) and, once the frame's on-fault steps (GoC's representation uplink) are
done, its recovery: inference rounds on the edge GPUs (recovery requests ahead of checks),
digital-twin verification between rounds (GoC motion-level), the command on the downlink,
and the recovery motion. A recovery that does not resolve the fault leaves a new fault of
the same level at the end of its motion, which later checks must detect again; the FDR time
of the original fault ends with the first successful recovery motion.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass, field

import simpy

from gocfdr_des.channel.budget import link_budget
from gocfdr_des.channel.shared_link import Radio, SharedLink
from gocfdr_des.frameworks.plan import FrameworkPlan
from gocfdr_des.frameworks.serving import CallCost
from gocfdr_des.results.records import StageRecord
from gocfdr_des.rng import stream
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.sim.cell import fault_schedule, shared_link, ue_distances_m, ue_radio
from gocfdr_des.sim.frames import Fault
from gocfdr_des.sim.gpu_pool import GpuPool
from gocfdr_des.sim.ue import Admission, CameraTiming, UEPipeline
from gocfdr_des.vocabulary import CHECK_PRIORITY, RECOVERY_PRIORITY


@dataclass(eq=False)
class FaultOutcome:
    """The life of one original fault: its attempts, records and resolution."""

    root: Fault
    attempts: list[Fault] = field(default_factory=list)  # root, then faults left by failures
    records: list[tuple[int, StageRecord]] = field(default_factory=list)  # (attempt, record)
    stop_records: list[StageRecord] = field(default_factory=list)
    rounds: int = 0
    teacher_calls: int = 0
    resolved_s: float | None = None
    gave_up: bool = False

    @property
    def done(self) -> bool:
        return self.resolved_s is not None or self.gave_up


@dataclass
class FdrCell:
    env: simpy.Environment
    plan: FrameworkPlan
    uplink: SharedLink
    downlink: SharedLink
    gpus: GpuPool
    ues: list[UEPipeline]
    outcomes: list[FaultOutcome]
    background: list[StageRecord]
    stop_s: float
    all_done: simpy.Event

    def run(self) -> None:
        self.env.run(until=simpy.AnyOf(self.env, [self.all_done, self.env.timeout(self.stop_s)]))


def send_stop(
    downlink: SharedLink, radio: Radio, stop_bytes: int, ue: int
) -> Generator[simpy.Event, object, StageRecord]:
    """The emergency-stop command down the downlink, as the stage record of its transfer."""
    record = yield from downlink.transfer(radio, stop_bytes)
    return StageRecord(
        -1,
        "stop_command",
        "downlink",
        "downlink",
        record.request_s,
        record.start_s,
        record.end_s,
        stop_bytes,
        "stop_command",
        ue,
    )


def serve_request(
    env: simpy.Environment, gpus: GpuPool, cost: CallCost, rng, priority: int
) -> Generator[simpy.Event, object, tuple[float, float]]:
    """Serve one inference request: on its tensor-parallel group of edge GPUs (queued by
    ``priority``), or remotely for an API model; returns (request time, start time)."""
    request_s = env.now
    if cost.remote:
        yield env.timeout(cost.sample_s(rng))
        return request_s, request_s
    with gpus.request(cost.gpus, priority) as grant:
        yield grant
        start_s = env.now
        yield env.timeout(cost.sample_s(rng))
    return request_s, start_s


class _Recovery:
    """Recovery processes of one cell (one instance, shared by its UEs)."""

    def __init__(
        self,
        cell: FdrCell,
        spec: ScenarioSpec,
        replication: int,
        down_radios: list[Radio],
        max_attempts: int,
    ):
        self.cell = cell
        self.spec = spec
        self.rng = stream(spec.seed, "rep", replication, "recovery")
        self.down_radios = down_radios
        self.max_attempts = max_attempts
        self.outcome_of: dict[int, FaultOutcome] = {}

    def track(self, outcome: FaultOutcome, fault: Fault) -> None:
        outcome.attempts.append(fault)
        self.outcome_of[id(fault)] = outcome

    def on_verdict(self, fault: Fault) -> None:
        """A check flagged the fault: the stop command leaves now."""
        self.cell.env.process(self._stop(fault))

    def on_detect(self, fault: Fault) -> None:
        """The flagging frame is done (on-fault uplink included): recovery starts."""
        self.cell.env.process(self._recover(fault))

    def _stop(self, fault: Fault) -> Generator[simpy.Event, object, None]:
        outcome = self.outcome_of[id(fault)]
        radio = self.down_radios[fault.ue]
        record = yield from send_stop(
            self.cell.downlink, radio, self.cell.plan.stop_bytes, fault.ue
        )
        outcome.stop_records.append(record)

    def _call(
        self, cost: CallCost, stage: str, frame: int, ue: int, out: list[StageRecord]
    ) -> Generator[simpy.Event, object, None]:
        request_s, start_s = yield from serve_request(
            self.cell.env, self.cell.gpus, cost, self.rng, RECOVERY_PRIORITY
        )
        location = "api" if cost.remote else "edge"
        out.append(
            StageRecord(
                frame,
                stage,
                location,
                cost.call.model,
                request_s,
                start_s,
                self.cell.env.now,
                None,
                cost.call.model,
                ue,
            )
        )

    def _recover(self, fault: Fault) -> Generator[simpy.Event, object, None]:
        env, plan, rng = self.cell.env, self.cell.plan.recovery, self.rng
        outcome = self.outcome_of[id(fault)]
        attempt = len(outcome.attempts) - 1
        frame = fault.frame
        assert frame is not None
        out: list[StageRecord] = []
        verified = False
        for cost in plan.rounds:
            outcome.rounds += 1
            yield from self._call(cost, "inference", frame.index, fault.ue, out)
            if plan.teacher is not None and rng.random() < plan.invalid_output_probability:
                outcome.teacher_calls += 1
                yield from self._call(plan.teacher, "teacher_inference", frame.index, fault.ue, out)
            if not plan.verify:
                break
            start_s = env.now
            yield env.timeout(plan.verification_s)
            out.append(
                StageRecord(
                    frame.index,
                    "dt_verification",
                    "edge",
                    "digital_twin",
                    start_s,
                    start_s,
                    env.now,
                    None,
                    None,
                    fault.ue,
                )
            )
            if rng.random() < plan.round_success_probability:
                verified = True
                break
        record = yield from self.cell.downlink.transfer(
            self.down_radios[fault.ue], plan.command_bytes
        )
        out.append(
            StageRecord(
                frame.index,
                "downlink",
                "downlink",
                "downlink",
                record.request_s,
                record.start_s,
                record.end_s,
                plan.command_bytes,
                "recovery_command",
                fault.ue,
            )
        )
        start_s = env.now
        yield env.timeout(float(plan.execution.sample(rng)))
        out.append(
            StageRecord(
                frame.index,
                "execution",
                "robot",
                f"robot@ue{fault.ue}",
                start_s,
                start_s,
                env.now,
                None,
                None,
                fault.ue,
            )
        )
        outcome.records.extend((attempt, r) for r in out)
        p = plan.verified_success_probability if verified else plan.unverified_success_probability
        if rng.random() < p:
            outcome.resolved_s = env.now
        elif len(outcome.attempts) < self.max_attempts:
            pipeline = self.cell.ues[fault.ue]
            left = Fault(fault.ue, len(pipeline.faults), env.now, fault.level, cause=fault)
            self.track(outcome, left)
            pipeline.add_fault(left)
        else:
            outcome.gave_up = True
        if all(o.done for o in self.cell.outcomes) and not self.cell.all_done.triggered:
            self.cell.all_done.succeed()


def _per_motion(
    cell: FdrCell, cost: CallCost, period_s: float, phase_s: float, ue: int, stop_s: float
) -> Generator[simpy.Event, object, None]:
    """Constraint writing before every motion (the baselines), loading the edge GPUs."""
    env = cell.env
    yield env.timeout(phase_s)
    index = 0
    while env.now < stop_s:
        request_s = env.now
        with cell.gpus.request(cost.gpus, CHECK_PRIORITY) as grant:
            yield grant
            start_s = env.now
            yield env.timeout(cost.mean_s)
        cell.background.append(
            StageRecord(
                index,
                "constraint_generation",
                "edge",
                cost.call.model,
                request_s,
                start_s,
                env.now,
                None,
                None,
                ue,
            )
        )
        index += 1
        yield env.timeout(max(0.0, request_s + period_s - env.now))


def _arrival_spec(spec: ScenarioSpec) -> ScenarioSpec:
    """The spec whose ``cell.faults`` is the point's fault-type arrival process."""
    assert spec.fdr is not None
    arrivals = spec.fdr.arrivals.get(spec.fdr.fault)
    if arrivals is None:
        return spec
    return spec.model_copy(update={"cell": spec.cell.model_copy(update={"faults": arrivals})})


def build_fdr_cell(spec: ScenarioSpec, plan: FrameworkPlan, replication: int = 0) -> FdrCell:
    """Wire one replication of the point's framework at every UE of the cell."""
    assert spec.fdr is not None  # the caller checked
    env = simpy.Environment()
    up_cfg, down_cfg = spec.channel.uplink, spec.channel.downlink or spec.channel.uplink
    uplink = shared_link(env, up_cfg, spec, replication, "uplink")
    downlink = shared_link(env, down_cfg, spec, replication, "downlink")
    gpus = GpuPool(env, spec.fdr.serving.gpus)
    distances = ue_distances_m(spec, replication)
    sim = spec.simulation
    cell = FdrCell(env, plan, uplink, downlink, gpus, [], [], [], 0.0, env.event())
    down_radios = []
    for ue, distance_m in enumerate(distances):
        budget = link_budget(down_cfg.model_copy(update={"distance_m": distance_m}))
        down_radios.append(Radio(f"edge->ue{ue}", budget))
    recovery = _Recovery(cell, spec, replication, down_radios, spec.fdr.max_attempts)
    level = plan.level
    probability = plan.detection_probability
    for ue, distance_m in enumerate(distances):
        budget = link_budget(up_cfg.model_copy(update={"distance_m": distance_m}))
        camera_rng = stream(spec.seed, "rep", replication, "ue", ue, "camera")
        period_s = plan.check_period_s
        phase_s = camera_rng.uniform(0.0, period_s) if spec.camera.random_phase else 0.0
        faults = []
        for f in fault_schedule(_arrival_spec(spec), ue, replication):
            fault = Fault(ue, f.index, f.time_s, level)
            outcome = FaultOutcome(fault)
            recovery.track(outcome, fault)
            cell.outcomes.append(outcome)
            faults.append(fault)
        pipeline = UEPipeline(
            env,
            ue,
            list(plan.detection_steps),
            link=uplink,
            radio=ue_radio(up_cfg, budget, spec, ue, replication),
            edge=gpus,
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
            record_frames=True,
            on_detect=recovery.on_detect,
            on_verdict=recovery.on_verdict,
            detection_probability=lambda _f, p=probability: p,
            detection_rng=stream(spec.seed, "rep", replication, "ue", ue, "detection"),
        )
        cell.ues.append(pipeline)
    last_fault_s = max((o.root.time_s for o in cell.outcomes), default=0.0)
    cell.stop_s = last_fault_s + sim.horizon_s
    motion_rng = stream(spec.seed, "rep", replication, "motions")
    for pipeline in cell.ues:
        env.process(pipeline.run_camera(cell.stop_s))
        if plan.per_motion is not None:
            phase = float(motion_rng.uniform(0.0, plan.motion_period_s))
            env.process(
                _per_motion(
                    cell, plan.per_motion, plan.motion_period_s, phase, pipeline.ue, cell.stop_s
                )
            )
    if not cell.outcomes:
        cell.all_done = env.event()
    return cell


def run_fdr(spec: ScenarioSpec, plan: FrameworkPlan, replication: int = 0) -> FdrCell:
    cell = build_fdr_cell(spec, plan, replication)
    cell.run()
    return cell
