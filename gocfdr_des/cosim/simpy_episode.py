"""Co-simulation: the SimPy clock and MuJoCo advance together (paper Sec. V-A, III-E).

One episode couples a task's physics to an FDR framework's timing:

* a **physics process** executes the plan one motion at a time, one control tick per
  ``control_period_s`` of SimPy time (``yield timeout`` first, then ``mj_step``), so physics
  never runs ahead of the clock; fault hooks (drops, placement noise, the human) act on it;
* the **camera** of the framework's UE pipeline captures at its check rate; each capture
  samples the physics state of the latest control tick at or before the capture time (a lag
  below one control period), computes the 3D scene graph and shows a fault when the
  detector of Sec. III-C fires on it (a missing expected triplet, or a robot next to the
  human during a motion). Which triplets are expected follows :func:`task_level_expected`:
  a lost grasp (a drop) on the next frame, a misplacement after its place step completes;
* the framework's check, uplink and edge steps take their modelled time (UE GPU, shared
  uplink, edge GPU pool), so a slow framework sees the fault late;
* at the verdict a **stop command** goes down the downlink; the robot keeps executing its
  current motion until it arrives, and then holds;
* **recovery**: the protocol of :mod:`gocfdr_des.sim.recovery` (the FDR DES's too) with
  the physics strategy of :mod:`gocfdr_des.cosim.physics_recovery`: each planning round is
  charged the framework's edge inference time, the planner proposes from the physics state
  at the end of the round, GoC motion-level proposals are verified in the digital twin
  (rounds until one verifies); the command (the proposal's structured text) goes down the
  downlink, and the recovery motion runs in physics: its duration is ``t_exe``. The
  nominal plan then resumes.

The episode's configuration is one :class:`EpisodeConfig` per point, built from the
validated scenario, and one :class:`EpisodeDraws` per replication.

FDR time runs from the fault (the physics event) to the end of the recovery motion, in
simulation time. A robot-human contact is recorded as a collision.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
import simpy

from gocfdr_des.cosim.episode_config import EpisodeConfig
from gocfdr_des.cosim.episode_draws import EpisodeDraws
from gocfdr_des.cosim.episode_media import EpisodeRecorder
from gocfdr_des.cosim.episode_timeline import CosimResult, EpisodeTimeline
from gocfdr_des.cosim.false_alarm_response import CosimFalseAlarms
from gocfdr_des.cosim.fault_detection import Detection, detect_motion_fault, detect_task_fault
from gocfdr_des.cosim.perceived_scene_graph import PipelineSceneGraphBuilder, cached_pipeline
from gocfdr_des.cosim.physics_recovery import PhysicsRecovery
from gocfdr_des.cosim.planners.context import Proposal, RecoveryContext
from gocfdr_des.cosim.shared_cell import SharedCell
from gocfdr_des.cosim.simpy_runner import CoupledRunner
from gocfdr_des.errors import ScenarioError
from gocfdr_des.frameworks.plan import FrameworkPlan
from gocfdr_des.frameworks.serving import CallCost
from gocfdr_des.results.records import StageRecord
from gocfdr_des.sim.frames import Fault
from gocfdr_des.sim.recovery import Attempt, execution_record
from gocfdr_des.sim.ue import CameraTiming
from gocfdr_des.sim.wiring import UEStreams, camera_phase_s, wire_network
from gocfdr_des.vocabulary import CHECK_PRIORITY, FAULT_LEVEL, framework_named
from gocfdr_des.world.faults import Fault as PhysicsFault
from gocfdr_des.world.faults import make_fault
from gocfdr_des.world.geometry import body_collision_geoms
from gocfdr_des.world.scene_graph import SceneGraphBuilder
from gocfdr_des.world.scenes import HUMAN_BODY, HUMAN_HAND_BODY
from gocfdr_des.world.task.initial_state import randomise_initial_state
from gocfdr_des.world.task.plans import PlanStep, nominal_plan
from gocfdr_des.world.task.specs import task_spec
from gocfdr_des.world.task.success import check_success
from gocfdr_des.world.triplets import Triplet, caption_of
from gocfdr_des.world.world import TimestepContractError, World

if TYPE_CHECKING:
    pass


def task_level_expected(runner: CoupledRunner) -> tuple[Triplet, ...]:
    """The triplets the task-level check of a capture expects (paper Sec. III-C).

    The rule, per kind of relation change:

    * **visible at once** -- the ``grasped by`` triplet of the latest completed pick is
      expected on every frame until the place motion of that object opens the gripper at
      its release pose (:meth:`CoupledRunner.carried_now`). A drop removes it at once, so
      the next processed frame's scene graph shows the drop, wherever the place motion is;
    * **visible at step completion** -- the placement triplets (``inside`` / ``standing
      on``) are expected once their place step has completed (``runner.delivered``): a
      misplaced object is still in the gripper, and then settling, until its place step
      ends, so the check that shows it is the first one after the step completes.
    """
    return tuple(dict.fromkeys((*runner.delivered, *runner.carried_now())))


class CosimEpisode:
    """One replication of a task with one physical fault under one framework.

    ``strategy`` makes the episode's recovery strategy (default: the
    :class:`~gocfdr_des.cosim.physics_recovery.PhysicsRecovery` of the planners; the recovery
    SLM's :class:`~gocfdr_des.slm.recovery.ModelRecovery` puts a language model in the loop).
    """

    def __init__(
        self,
        config: EpisodeConfig,
        plan: FrameworkPlan,
        draws: EpisodeDraws,
        *,
        record_media: bool = False,
        strategy: Callable[[CosimEpisode], PhysicsRecovery] | None = None,
        cell: SharedCell | None = None,
    ):
        self.config = config
        self.cell = cell  # a factory's cell: its clock, network and UE index (None: alone)
        self.ue = cell.ue if cell is not None else 0
        self._strategy = strategy
        self.plan = plan
        self.task = config.task
        self.draws = draws
        self.streams = draws.streams
        self.replication = draws.replication
        self.env = cell.env if cell is not None else simpy.Environment()
        try:
            self.world = World.from_scene(task_spec(self.task).scene, config.control_period_s)
        except TimestepContractError as error:
            raise ScenarioError(str(error), path="cosim.control_period") from error
        randomise_initial_state(self.world, np.random.default_rng(draws.seed))
        self.max_step_s = config.max_step_s
        self.max_wait_s = config.max_wait_s
        self.monitor_s = config.monitor_s
        self.horizon_s = config.horizon_s
        self.runner = CoupledRunner(self, nominal_plan(self.world, self.task))
        self.measured = config.measured_for(plan.framework)
        self.pipeline_graph, self.builder = self._scene_graph_builder(config, plan)
        layout = self.world.layout
        self.robot_captions = [caption_of(r, layout) for r in layout.robots]
        fault_kind = draws.fault_kind
        self.timeline = EpisodeTimeline(fault_kind, FAULT_LEVEL.get(fault_kind or ""))
        self.physics_faults = self._physics_faults(config, draws)
        self.des_fault: Fault | None = None
        self.detection: Detection | None = None
        self.context: RecoveryContext | None = None
        self.landed_s: float | None = None
        self._attempt_closed_s = 0.0  # end of the latest attempt (a later one waits from it)
        self.given_up = False
        self.alarms = CosimFalseAlarms(self, config.false_alarms == "act", self.streams.false_alarm)
        self.constraint_calls = 0
        self.recorder: EpisodeRecorder | None = None
        if record_media:
            width, height, fps = config.media_size
            self.recorder = EpisodeRecorder(self.world, width, height, fps)
        self.done = self.env.event()
        self._mark_contact_geoms()
        self._wire()

    def _scene_graph_builder(
        self, config: EpisodeConfig, plan: FrameworkPlan
    ) -> tuple[bool, SceneGraphBuilder | PipelineSceneGraphBuilder]:
        """Whether the real perception pipeline makes the scene graphs, and their builder
        (the pipeline on rendered frames, or the physics state with perception noise)."""
        source = config.scene_graph_source
        pipeline_graph = source is not None and source.runs_pipeline(plan.framework)
        if source is not None and pipeline_graph:  # the real perception pipeline
            return pipeline_graph, PipelineSceneGraphBuilder(
                self.world,
                cached_pipeline(source.weights, source.device),
                source.rate_hz,
                self.streams.perception,
                config.camera,
            )
        return pipeline_graph, SceneGraphBuilder(
            self.world,
            config.measured_noise[None] if self.measured else config.perception_noise,  # type: ignore[index]
            self.streams.perception,
        )

    def _physics_faults(self, config: EpisodeConfig, draws: EpisodeDraws) -> list[PhysicsFault]:
        """The episode's injected fault, drawn from its own stream (none: a nominal run)."""
        fault_kind = draws.fault_kind
        if fault_kind is None:
            return []
        options: dict[str, Any] = {}
        if fault_kind == "external_disturbance":
            options = {"mode": config.disturbance_mode, "dwell_s": config.disturbance_dwell_s}
        return [make_fault(fault_kind, draws.fault_time_s, self.streams.fault_effect, **options)]

    def _mark_contact_geoms(self) -> None:
        """The human's and the robots' collision geoms, and the table of robot-human geom
        pairs: one lookup per contact in ``check_collision``."""
        self._human_geoms = set(
            body_collision_geoms(
                self.world.model,
                [self.world.body_id(HUMAN_BODY), self.world.body_id(HUMAN_HAND_BODY)],
            ).tolist()
        )
        robot_geoms: set[int] = set()
        for handles in self.world.robots.values():
            robot_geoms |= set(
                body_collision_geoms(self.world.model, list(handles.body_ids)).tolist()
            )
        self._is_human = np.zeros(self.world.model.ngeom, dtype=bool)
        self._is_human[list(self._human_geoms)] = True
        self._is_robot = np.zeros(self.world.model.ngeom, dtype=bool)
        self._is_robot[list(robot_geoms)] = True
        human, robot = self._is_human, self._is_robot
        self._robot_human_pair = (human[:, None] & robot[None, :]) | (robot[:, None] & human)

    # -- wiring --------------------------------------------------------------------------
    def _wire(self) -> None:
        spec, env, plan = self.config.network, self.env, self.plan
        # alone: one UE at its links' own distances; the replication's own channel streams
        if self.cell is not None:
            net = self.cell.network
        else:
            net = wire_network(
                env, spec, self.replication, [None], self.config.edge_gpus, downlink=True
            )
        assert net.downlink is not None
        self.network = net
        self.uplink, self.downlink, self.gpus = net.uplink, net.downlink, net.gpus
        streams = self.streams
        self.recovery = (
            self._strategy(self)
            if self._strategy is not None
            else PhysicsRecovery(self, streams.planner, streams.attempt)
        )
        self.protocol = net.recovery_protocol(plan, streams.recovery_costs)
        period_s = plan.check_period_s
        phase_s = camera_phase_s(spec, period_s, streams.camera)
        # measured noise or the pipeline: the graph's errors are the checks' errors
        p = 1.0 if self.measured or self.pipeline_graph else plan.detection_probability
        self.pipeline = net.pipeline(
            self.ue,  # the UE's index in the cell
            list(plan.detection_steps),
            CameraTiming(period_s, phase_s, spec.camera.jitter_s, "periodic"),
            UEStreams(streams.stage_costs, streams.camera, streams.detection),
            [],
            record_frames=False,
            on_detect=self._on_detect,
            on_verdict=self._on_verdict,
            detection_probability=lambda _f: p,
            observe=self._observe,
            on_clear_check=self.alarms.on_clear_check,
        )

    # -- physics side ------------------------------------------------------------------------
    def after_physics_step(self) -> None:
        self.check_collision()
        if self.recorder is not None:
            self.recorder.maybe_capture()

    def on_motion_start(self) -> None:
        """The baselines write constraints before every motion (loads the edge GPUs; the
        motion does not wait for them)."""
        if self.plan.per_motion is not None:
            self.env.process(self._constraints(self.plan.per_motion))

    def _constraints(self, cost: CallCost) -> Generator[simpy.Event, object, None]:
        yield from self.network.server.serve_mean(cost, CHECK_PRIORITY)
        self.constraint_calls += 1

    def check_collision(self) -> None:
        """Record the first robot-human contact (vectorised over the contact list)."""
        if self.timeline.collision_s is not None:
            return
        data = self.world.data
        count = data.ncon
        if count == 0:
            return
        pairs = data.contact.geom[:count]
        # the usual case: the human touches nothing (take and count_nonzero: a third of the
        # cost of fancy indexing and .any() for a dozen contacts)
        if not np.count_nonzero(self._is_human.take(pairs)):
            return
        hit = self._robot_human_pair[pairs[:, 0], pairs[:, 1]]
        if hit.any():
            self.timeline.collision_s = self.world.time_s
            k = int(np.argmax(hit))
            model = self.world.model
            names = [
                mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, int(g)) or str(g)
                for g in pairs[k]
            ]
            bodies = [
                mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.geom_bodyid[g]))
                for g in pairs[k]
            ]
            self.timeline.collision_with = f"{names[0]} ({bodies[0]}) - {names[1]} ({bodies[1]})"

    def on_step_end(self, index: int, step: PlanStep, status: str) -> None:
        """Placement noise occurs when its place step lets the object go off target."""
        event = self._fault_event()
        if (
            event is not None
            and event.kind == "placement_noise"
            and self.landed_s is None
            and step.action == "place"
            and event.step_index == index
        ):
            self.landed_s = self.world.time_s

    def _fault_time_s(self, event) -> float:
        """The fault's occurrence: the drop, the human starting to move, or the landing of
        the misplaced object (its place step's end)."""
        if event.kind == "placement_noise" and self.landed_s is not None:
            return self.landed_s
        return event.time_s

    def _fault_event(self):
        for fault in self.physics_faults:
            if fault.event is not None:
                return fault.event
        return None

    def _observe(self, capture_s: float) -> list[Fault]:
        """The faults this capture shows: its scene graph run through the detectors of
        Sec. III-C (:func:`task_level_expected` says which triplets the task-level check
        expects at this instant).

        The verdict comes when the frame has been processed (capture + the framework's stage
        costs in the UE pipeline); the scene graph is the capture's, so no detection time is
        taken from the physics event itself."""
        runner = self.runner
        if runner.finished and self.cell is not None:  # a factory's finished cell: it holds
            return []
        if self.measured:  # the measured noise of the frames' state: fault-free until the fault
            event = self._fault_event()
            assert self.config.measured_noise is not None
            self.builder.noise = self.config.measured_noise[event.kind if event else None]
        graph = self.builder.compute()
        found: Detection | None = None
        if runner.motion is not None and not runner.motion.finished:
            found = detect_motion_fault(graph, self.robot_captions, step_index=runner.step_index)
        expected = task_level_expected(runner)
        if found is None and expected:
            found = detect_task_fault(graph, expected, runner.step_index)
        if found is None:
            return []
        event = self._fault_event()
        if event is None:
            self.alarms.raise_alarm(capture_s, found.level)  # perception errors only
            return []
        if self.des_fault is not None:  # an attempt is open: show it until a check flags it
            return [self.des_fault] if self.des_fault.verdict_s is None else []
        if self.timeline.attempts >= self._max_attempts():
            self.given_up = True
            return []
        if self.timeline.fault_s is None:
            self.timeline.fault_s = self._fault_time_s(event)
            self.timeline.visible_s = capture_s
        self.des_fault = Fault(self.ue, self.timeline.attempts, self.timeline.fault_s, event.level)
        self.timeline.attempts += 1
        self.detection = found
        return [self.des_fault]

    def _max_attempts(self) -> int:
        return self.config.max_attempts

    # -- DES side ------------------------------------------------------------------------------
    def _on_verdict(self, fault: Fault) -> None:
        if self.timeline.verdict_s is None:
            self.timeline.verdict_s = self.env.now
        self.env.process(self._stop())

    def _stop(self) -> Generator[simpy.Event, object, None]:
        record = yield from self.protocol.stop(self.ue)
        self.runner.stop_requested = True
        if self.timeline.stop_arrival_s is None:
            self.timeline.stop_arrival_s = self.env.now
        self.timeline.stages.append(record)

    def _on_detect(self, fault: Fault) -> None:
        self._record_detecting_frame(fault)
        attempt = Attempt(ue=self.ue, frame=-1, tally=self.timeline, records=self.timeline.stages)
        self.env.process(self.protocol.recover(self.recovery, attempt))

    def _record_detecting_frame(self, fault: Fault) -> None:
        """The attempt's detecting frame, as the FDR DES counts it (paper Sec. III-E): the
        wait for its capture (from the fault, or from the end of the previous attempt), its
        admission wait, and each of its pipeline steps, flagged before or after the verdict
        (:func:`gocfdr_des.vocabulary.fdr_category` turns them into FDR categories)."""
        frame = fault.frame
        if frame is None or fault.verdict_s is None or self.timeline.fault_s is None:
            return
        opened_s = max(self.timeline.fault_s, self._attempt_closed_s)
        admitted_s = frame.admitted_s if frame.admitted_s is not None else frame.capture_s
        wait = StageRecord(
            frame.index,
            "frame_wait",
            "camera",
            "camera",
            opened_s,
            opened_s,
            frame.capture_s,
            None,
            None,
        )
        admission = StageRecord(
            frame.index,
            "admission",
            "ue",
            "ue",
            frame.capture_s,
            admitted_s,
            admitted_s,
            None,
            None,
        )
        stages = self.timeline.frame_stages
        stages.extend([(wait, True), (admission, True)])
        stages.extend((r, r.end_s <= fault.verdict_s + 1e-12) for r in frame.steps)

    def path_clear(self) -> bool:
        """GoC after a motion-level recovery: the way to the interrupted goal is clear."""
        return self.recovery.path_clear()

    def waits_for_clear_path(self) -> bool:
        return (
            framework_named(self.plan.framework).twin_verified
            and self.plan.recovery.verify
            and self.context is not None
            and self.context.level == "motion"
        )

    def on_recovery_done(self, proposal: Proposal, attempt_start_s: float) -> None:
        """An attempt's recovery motion ended: it has an ``execution`` stage record from its
        own start (one per attempt that moved the robot, like the FDR DES's t_exe draws)."""
        if proposal.steps or self.timeline.recovery_start_s is not None:
            self.timeline.recovery_end_s = self.world.time_s
        if proposal.steps:
            self.timeline.stages.append(
                execution_record(self.ue, -1, "robot", attempt_start_s, self.world.time_s)
            )
        self.des_fault = None  # the attempt is over; if the fault persists, a new one opens
        self._attempt_closed_s = self.world.time_s

    # -- run ----------------------------------------------------------------------------------
    def run(self) -> CosimResult:
        """Run the episode alone on its own clock, to its end or the horizon."""
        env = self.env
        self.start()
        env.run(until=simpy.AnyOf(env, [self.done, env.timeout(self.horizon_s)]))
        return self.result()

    def start(self) -> None:
        """Start the episode's physics and camera processes on its clock."""
        hooks = list(self.physics_faults)
        self.env.process(self.runner.process(hooks))
        self.env.process(self.pipeline.run_camera(self.horizon_s))

    def result(self) -> CosimResult:
        """The episode's outcome once its clock has stopped (closes its renderers)."""
        if isinstance(self.builder, PipelineSceneGraphBuilder):
            self.builder.close()  # the camera's GL context (its counts stay readable)
        self.recovery.close()
        report = check_success(self.world, self.task)
        collided = self.timeline.collision_s is not None
        reasons = list(report.reasons) + (["robot collided with the human"] if collided else [])
        return CosimResult(
            success=report.success and not collided and self.runner.finished,
            reasons=tuple(reasons) if self.runner.finished else (*reasons, "horizon reached"),
            sim_time_s=self.world.time_s,
            timeline=self.timeline,
            false_alarms=self.alarms.raised,
            false_alarms_acted=self.alarms.acted,
            false_alarm_halt_s=self.alarms.halt_s,
            frames_captured=self.pipeline.captured,
            frames_processed=self.pipeline.processed,
        )
