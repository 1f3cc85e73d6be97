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

from gocfdr_des.channel.shared_link import SharedLink
from gocfdr_des.frameworks.plan import FrameworkPlan
from gocfdr_des.frameworks.serving import CallCost
from gocfdr_des.results.records import StageRecord
from gocfdr_des.rng import stream
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.sim.cell import fault_schedule, ue_distances_m
from gocfdr_des.sim.edge_server import EdgeServer
from gocfdr_des.sim.false_alarms import FalseAlarmTally
from gocfdr_des.sim.frames import Fault
from gocfdr_des.sim.gpu_pool import GpuPool
from gocfdr_des.sim.recovery import Attempt, RecoveryProtocol, Verdict, execution_record
from gocfdr_des.sim.ue import CameraTiming, UEPipeline
from gocfdr_des.sim.wiring import UEStreams, camera_phase_s, wire_network
from gocfdr_des.vocabulary import CHECK_PRIORITY


@dataclass(eq=False)
class FaultOutcome:
    """The life of one original fault: its attempts, records and resolution."""

    root: Fault
    attempts: list[Fault] = field(default_factory=list)  # root, then faults left by failures
    records: list[tuple[int, StageRecord]] = field(default_factory=list)  # (attempt, record)
    stop_records: list[StageRecord] = field(default_factory=list)
    rounds: int = 0
    teacher_calls: int = 0
    unusable_answers: int = 0  # task-level answers that executed nothing (no teacher)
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
    server: EdgeServer  # how the GPUs serve language-model requests
    ues: list[UEPipeline]
    outcomes: list[FaultOutcome]
    background: list[StageRecord]
    stop_s: float
    all_done: simpy.Event
    # a measured detection (fdr.detection): per UE, fault-free checks, the false alarms
    # drawn on them and the robot's halts while each is answered
    false_alarms: FalseAlarmTally | None = None

    def run(self) -> None:
        self.env.run(until=simpy.AnyOf(self.env, [self.all_done, self.env.timeout(self.stop_s)]))


class _ModelledRecovery:
    """The DES's recovery strategy (one instance per cell, shared by its UEs): modelled
    teacher calls, verification outcomes, execution times and success probabilities; a
    failed attempt leaves a new fault of the same level at the end of its motion."""

    def __init__(self, cell: FdrCell, protocol: RecoveryProtocol, max_attempts: int):
        self.cell = cell
        self.protocol = protocol
        self.rng = protocol.rng
        self.max_attempts = max_attempts
        self.outcome_of: dict[int, FaultOutcome] = {}
        self.fault_of: dict[int, tuple[Fault, int]] = {}  # by attempt: its fault and index
        self.unusable: set[int] = set()  # attempts whose answer was invalid (no teacher)

    def track(self, outcome: FaultOutcome, fault: Fault) -> None:
        outcome.attempts.append(fault)
        self.outcome_of[id(fault)] = outcome

    def on_verdict(self, fault: Fault) -> None:
        """A check flagged the fault: the stop command leaves now."""
        self.cell.env.process(self._stop(fault))

    def on_detect(self, fault: Fault) -> None:
        """The flagging frame is done (on-fault uplink included): recovery starts."""
        outcome = self.outcome_of[id(fault)]
        assert fault.frame is not None
        attempt = Attempt(ue=fault.ue, frame=fault.frame.index, tally=outcome)
        self.fault_of[id(attempt)] = (fault, len(outcome.attempts) - 1)
        self.cell.env.process(self.protocol.recover(self, attempt))

    def _stop(self, fault: Fault) -> Generator[simpy.Event, object, None]:
        record = yield from self.protocol.stop(fault.ue)
        self.outcome_of[id(fault)].stop_records.append(record)

    def prepare(self, attempt: Attempt) -> Generator[simpy.Event, object, None]:
        yield from ()

    def propose(
        self, protocol: RecoveryProtocol, attempt: Attempt
    ) -> Generator[simpy.Event, object, bool]:
        """An invalid output (with its probability) goes to the teacher model; without a
        teacher it is unusable: nothing will be executed and the fault re-opens."""
        plan = protocol.plan
        if plan.teacher is not None:
            if self.rng.random() < plan.invalid_output_probability:
                self.outcome_of[id(self.fault_of[id(attempt)][0])].teacher_calls += 1
                yield from protocol.call(plan.teacher, "teacher_inference", attempt)
        elif (
            plan.invalid_output_probability > 0
            and self.rng.random() < plan.invalid_output_probability
        ):
            self.unusable.add(id(attempt))
            self.outcome_of[id(self.fault_of[id(attempt)][0])].unusable_answers += 1
        return True

    def verify(
        self, attempt: Attempt, duration_s: float
    ) -> Generator[simpy.Event, object, Verdict]:
        yield self.cell.env.timeout(duration_s)
        return Verdict(self.rng.random() < self.protocol.plan.round_success_probability)

    def command_bytes(self, attempt: Attempt) -> int:
        return self.protocol.plan.command_bytes

    def execute(self, attempt: Attempt) -> Generator[simpy.Event, object, None]:
        env, plan = self.cell.env, self.protocol.plan
        fault, index = self.fault_of.pop(id(attempt))
        outcome = self.outcome_of[id(fault)]
        start_s = env.now
        unusable = id(attempt) in self.unusable
        self.unusable.discard(id(attempt))
        if not unusable:  # an unusable answer moves nothing
            yield env.timeout(float(plan.execution.sample(self.rng)))
            attempt.records.append(
                execution_record(fault.ue, attempt.frame, f"robot@ue{fault.ue}", start_s, env.now)
            )
        outcome.records.extend((index, r) for r in attempt.records)
        verified = attempt.verified
        p = plan.verified_success_probability if verified else plan.unverified_success_probability
        if not unusable and self.rng.random() < p:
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
        request_s, start_s = yield from cell.server.serve_mean(cost, CHECK_PRIORITY)
        cell.background.append(
            StageRecord(
                frame=index,
                stage="constraint_generation",
                location="edge",
                resource=cost.call.model,
                request_s=request_s,
                start_s=start_s,
                end_s=env.now,
                payload_bytes=None,
                representation=None,
                ue=ue,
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
    distances = ue_distances_m(spec, replication)
    net = wire_network(env, spec, replication, distances, spec.fdr.serving.gpus, downlink=True)
    assert net.downlink is not None
    sim = spec.simulation
    cell = FdrCell(
        env, plan, net.uplink, net.downlink, net.gpus, net.server, [], [], [], 0.0, env.event()
    )
    protocol = net.recovery_protocol(plan, stream(spec.seed, "rep", replication, "recovery"))
    recovery = _ModelledRecovery(cell, protocol, spec.fdr.max_attempts)
    probability = plan.detection_probability
    period_s = plan.check_period_s
    if plan.detection_source:  # measured (fdr.detection): its false alarms act
        acts = spec.fdr.detection.false_alarms == "act"
        cell.false_alarms = FalseAlarmTally(
            plan.false_alarm_probability,
            [
                stream(spec.seed, "rep", replication, "ue", ue, "false_alarm")
                for ue in range(len(distances))
            ],
            protocol=protocol if acts else None,
            inference_rng=stream(spec.seed, "rep", replication, "false_alarm", "inference"),
            records=cell.background,
        )
    for ue in range(len(distances)):
        streams = UEStreams.named(spec, replication, ue)
        phase_s = camera_phase_s(spec, period_s, streams.camera)
        faults = []
        for f in fault_schedule(_arrival_spec(spec), ue, replication):
            fault = Fault(ue, f.index, f.time_s, plan.level)
            outcome = FaultOutcome(fault)
            recovery.track(outcome, fault)
            cell.outcomes.append(outcome)
            faults.append(fault)
        camera = CameraTiming(
            period_s,
            spec.camera.first_capture_s + phase_s,
            spec.camera.jitter_s,
            spec.camera.trigger,
        )
        pipeline = net.pipeline(
            ue,
            list(plan.detection_steps),
            camera,
            streams,
            faults,
            on_detect=recovery.on_detect,
            on_verdict=recovery.on_verdict,
            detection_probability=lambda _f, p=probability: p,
            on_clear_check=cell.false_alarms.hook(ue) if cell.false_alarms else None,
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
