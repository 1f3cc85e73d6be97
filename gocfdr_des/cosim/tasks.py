"""The paper's three tasks (Sec. V-A): nominal plans, initial-state randomisation, success checks.

A plan is an ordered list of :class:`PlanStep` (robot, motion), executed one motion at a time
by :class:`PlanRunner`; two-arm tasks alternate the arms and send each arm back to its rest
pose before the other one moves, so the arms never share the workspace at the same time.
Every step declares the triplets the scene graph must contain after it completes (paper
Sec. III-C: e.g. ``(large parcel, grasped by, left robot)`` after a pick).

Seeds randomise each object's initial pose: planar offset uniform in
``[-INIT_JITTER_XY_M, +INIT_JITTER_XY_M]`` per axis and yaw uniform in
``[-INIT_JITTER_YAW_RAD, +INIT_JITTER_YAW_RAD]``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import mujoco
import numpy as np

from gocfdr_des.cosim.physics.control import Arm, GraspSpec, Motion, MoveTo, Pick, Place
from gocfdr_des.cosim.physics.geometry import (
    body_aabb_m,
    body_collision_geoms,
    body_speed_m_s,
    geom_aabbs_m,
    tilt_rad,
)
from gocfdr_des.cosim.physics.ik import ToolPose
from gocfdr_des.cosim.physics.robot import HOME_QPOS_RAD
from gocfdr_des.cosim.physics.world import World
from gocfdr_des.cosim.triplets import Triplet, caption_of

if TYPE_CHECKING:
    from gocfdr_des.cosim.detection import Detection
    from gocfdr_des.cosim.faults import FaultEvent

__all__ = [
    "INIT_JITTER_XY_M",
    "INIT_JITTER_YAW_RAD",
    "TASK_NAMES",
    "EpisodeHook",
    "EpisodeResult",
    "PlanRunner",
    "PlanStep",
    "StepRecord",
    "SuccessReport",
    "TaskSpec",
    "check_success",
    "make_world",
    "nominal_plan",
    "randomise_initial_state",
    "run_nominal",
    "task_spec",
]

TASK_NAMES: tuple[str, ...] = ("workpiece_sorting", "grocery_packing", "parcel_palletising")

INIT_JITTER_XY_M = 0.015
"""Half-range of the uniform planar offset of each object's initial position."""
INIT_JITTER_YAW_RAD = 0.1
"""Half-range of the uniform initial yaw of each object."""
SETTLE_S = 1.0
"""Arms hold this long after the plan before success is checked."""
REST_SPEED_M_S = 0.02
"""An object is resting when its speed is below this."""
MAX_TILT_RAD = np.deg2rad(10.0)
"""Stable stacking: each parcel's tilt from upright stays below this."""
SUPPORT_TOL_M = 0.012
"""Vertical tolerance between an object's bottom and its support's top."""
WALL_TOL_M = 0.012
"""Containers' and bin's walls: an item must lie this far inside their outer AABB."""

ActionKind = Literal["pick", "place", "retreat"]


# ------------------------------------------------------------------------- task specs
@dataclass(frozen=True)
class Placement:
    """One item's job: who carries it where, and where it counts as delivered.

    ``slot_xy_m`` is relative to ``target`` body's origin; ``support`` is the body the item
    must end up on (``target`` itself unless stacking), ``relation`` its expected relation.
    """

    obj: str
    robot: str
    target: str
    slot_xy_m: tuple[float, float] = (0.0, 0.0)
    yaw_rad: float = 0.0
    support: str | None = None
    relation: Literal["inside", "standing on"] = "inside"


@dataclass(frozen=True)
class TaskSpec:
    """A task: scene, grasps per object and ordered placements."""

    name: str
    scene: str
    grasps: dict[str, GraspSpec]
    placements: tuple[Placement, ...]


_TASKS: dict[str, TaskSpec] = {
    "workpiece_sorting": TaskSpec(
        name="workpiece_sorting",
        scene="workpiece_sorting",
        grasps={c: GraspSpec(0.0) for c in ("red_workpiece", "green_workpiece", "blue_workpiece")},
        placements=tuple(
            Placement(f"{c}_workpiece", "arm", f"{c}_container") for c in ("red", "green", "blue")
        ),
    ),
    "grocery_packing": TaskSpec(
        name="grocery_packing",
        scene="grocery_packing",
        grasps={
            "milk_carton": GraspSpec(0.045),
            "banana": GraspSpec(0.004),
            "cup": GraspSpec(0.02),
        },
        placements=(
            Placement("milk_carton", "left", "bin", (-0.09, 0.0)),
            Placement("banana", "right", "bin", (0.0, 0.0), yaw_rad=np.pi / 2),
            Placement("cup", "right", "bin", (0.09, 0.0)),
        ),
    ),
    "parcel_palletising": TaskSpec(
        name="parcel_palletising",
        scene="parcel_palletising",
        grasps={
            "large_parcel": GraspSpec(0.015),
            "medium_parcel": GraspSpec(0.01),
            "small_parcel": GraspSpec(0.0),
        },
        placements=(
            Placement("large_parcel", "left", "pallet", relation="standing on"),
            Placement(
                "medium_parcel", "right", "pallet", support="large_parcel", relation="standing on"
            ),
            Placement(
                "small_parcel", "left", "pallet", support="medium_parcel", relation="standing on"
            ),
        ),
    ),
}


def task_spec(task: str) -> TaskSpec:
    """The spec of ``task``; raises ValueError for an unknown name."""
    if task not in _TASKS:
        raise ValueError(f"Unknown task {task!r}; expected one of {', '.join(TASK_NAMES)}")
    return _TASKS[task]


# ------------------------------------------------------------------------------ plans
@dataclass(frozen=True)
class PlanStep:
    """One (robot, motion) step of a plan and the triplets expected after it."""

    robot: str
    action: ActionKind
    obj: str | None
    make: Callable[[Arm], Motion] = field(repr=False)
    expected: tuple[Triplet, ...] = ()

    @property
    def label(self) -> str:
        """E.g. ``left: pick(large_parcel)``."""
        return f"{self.robot}: {self.action}({self.obj or ''})"


def _geoms(world: World, body: str) -> np.ndarray:
    return body_collision_geoms(world.model, [world.body_id(body)])


def support_top_z_m(world: World, body: str) -> float:
    """Top of a body's lowest collision geom: table top, container or bin floor, pallet deck,
    or the top of a parcel."""
    geoms = _geoms(world, body)
    centres, halves = geom_aabbs_m(world.model, world.data, geoms)
    lowest = int(np.argmin(centres[:, 2] - halves[:, 2]))
    return float(centres[lowest, 2] + halves[lowest, 2])


def _half_height_m(world: World, body: str) -> float:
    lo, hi = body_aabb_m(world.model, world.data, _geoms(world, body))
    return float(hi[2] - lo[2]) / 2.0


def rest_pose(world: World, robot: str) -> ToolPose:
    """The arm's rest pose: the TCP pose at the home joint configuration."""
    handles = world.robots[robot]
    kin = mujoco.MjData(world.model)
    kin.qpos[handles.qpos_adr] = HOME_QPOS_RAD
    mujoco.mj_kinematics(world.model, kin)
    rot = kin.site_xmat[handles.tcp_site].reshape(3, 3)
    return ToolPose.at(kin.site_xpos[handles.tcp_site], float(np.arctan2(rot[1, 0], rot[0, 0])))


def nominal_plan(world: World, task: str) -> list[PlanStep]:
    """The nominal plan of ``task`` for the world's current (randomised) initial state.

    Place targets come from the fixtures' poses and the items' heights; stacked items go
    on top of the nominal height of the stack below.
    """
    spec = task_spec(task)
    layout = world.layout
    steps: list[PlanStep] = []
    stack_top: dict[str, float] = {}
    for i, job in enumerate(spec.placements):
        grasp = spec.grasps[job.obj]
        obj_c, robot_c = caption_of(job.obj, layout), caption_of(job.robot, layout)
        base = world.body_pos_m(job.target)
        floor = stack_top.get(job.target, support_top_z_m(world, job.target))
        half = _half_height_m(world, job.obj)
        target = (base[0] + job.slot_xy_m[0], base[1] + job.slot_xy_m[1], floor + half)
        if job.relation == "standing on":  # the next item stacks on this one
            stack_top[job.target] = floor + 2 * half
        support = job.support or job.target
        steps.append(
            PlanStep(
                job.robot,
                "pick",
                job.obj,
                lambda arm, o=job.obj, g=grasp: Pick(arm, obj=o, grasp_spec=g),
                (Triplet(obj_c, "grasped by", robot_c),),
            )
        )
        steps.append(
            PlanStep(
                job.robot,
                "place",
                job.obj,
                lambda arm, o=job.obj, t=target, y=job.yaw_rad, g=grasp: Place(
                    arm, obj=o, target_pos_m=t, target_yaw_rad=y, grasp_spec=g
                ),
                (Triplet(obj_c, job.relation, caption_of(support, layout)),),
            )
        )
        nxt = spec.placements[i + 1].robot if i + 1 < len(spec.placements) else None
        if nxt != job.robot and len(layout.robots) > 1:
            rest = rest_pose(world, job.robot)
            steps.append(
                PlanStep(job.robot, "retreat", None, lambda arm, p=rest: MoveTo(arm, target=p))
            )
    return steps


def randomise_initial_state(world: World, rng: np.random.Generator) -> None:
    """Jitter every object's planar position and yaw (see the module docstring)."""
    for obj in world.layout.objects:
        adr = world.free_joint_qpos_adr(obj)
        pos = world.data.qpos[adr : adr + 3].copy()
        pos[:2] += rng.uniform(-INIT_JITTER_XY_M, INIT_JITTER_XY_M, size=2)
        yaw = rng.uniform(-INIT_JITTER_YAW_RAD, INIT_JITTER_YAW_RAD)
        dq = np.empty(4)
        mujoco.mju_axisAngle2Quat(dq, np.array([0.0, 0.0, 1.0]), yaw)
        quat = np.empty(4)
        mujoco.mju_mulQuat(quat, dq, world.data.qpos[adr + 3 : adr + 7].copy())
        world.set_object_pose(obj, pos, quat)


def make_world(task: str, seed: int) -> World:
    """World of ``task`` with the initial state randomised from ``seed``."""
    world = World.from_scene(task_spec(task).scene)
    randomise_initial_state(world, np.random.default_rng(seed))
    return world


# ------------------------------------------------------------------------- success
@dataclass(frozen=True)
class SuccessReport:
    """Outcome of a task's success check; ``reasons`` says what failed."""

    success: bool
    reasons: tuple[str, ...] = ()


def _held(world: World, obj: str) -> bool:
    body = world.body_id(obj)
    return any(int(world.model.eq_obj2id[w]) == body for w in world.active_welds())


def _inside(world: World, obj: str, container: str) -> str | None:
    lo, hi = body_aabb_m(world.model, world.data, _geoms(world, obj))
    c_lo, c_hi = body_aabb_m(world.model, world.data, _geoms(world, container))
    floor = support_top_z_m(world, container)
    margin = WALL_TOL_M
    if np.any(lo[:2] < c_lo[:2] + margin) or np.any(hi[:2] > c_hi[:2] - margin):
        return f"{obj} is not within the walls of {container}"
    if abs(lo[2] - floor) > SUPPORT_TOL_M:
        return f"{obj} bottom at {lo[2]:.3f} m is not on the floor of {container} ({floor:.3f} m)"
    return None


def _stands_on(world: World, obj: str, support: str) -> str | None:
    lo, hi = body_aabb_m(world.model, world.data, _geoms(world, obj))
    s_lo, s_hi = body_aabb_m(world.model, world.data, _geoms(world, support))
    centre = (lo + hi) / 2
    if np.any(centre[:2] < s_lo[:2]) or np.any(centre[:2] > s_hi[:2]):
        return f"{obj} centre is not above {support}"
    if abs(lo[2] - s_hi[2]) > SUPPORT_TOL_M:
        return f"{obj} bottom at {lo[2]:.3f} m is not on {support} top ({s_hi[2]:.3f} m)"
    tilt = tilt_rad(world.body_quat(obj))
    if tilt > MAX_TILT_RAD:
        return f"{obj} tilts {np.rad2deg(tilt):.1f} deg > {np.rad2deg(MAX_TILT_RAD):.0f} deg"
    return None


def check_success(world: World, task: str) -> SuccessReport:
    """The paper's success criterion of ``task`` on the current state.

    - sorting: every workpiece inside the container of its colour;
    - packing: every item inside the bin's walls, resting on its floor;
    - palletising: large on the pallet, medium on large, small on medium (larger below),
      each tilted less than :data:`MAX_TILT_RAD`.

    In all tasks every item must also be released and resting (speed below
    :data:`REST_SPEED_M_S`).
    """
    reasons: list[str] = []
    for job in task_spec(task).placements:
        if _held(world, job.obj):
            reasons.append(f"{job.obj} is still grasped")
        speed = body_speed_m_s(world.model, world.data, world.body_id(job.obj))
        if speed > REST_SPEED_M_S:
            reasons.append(f"{job.obj} moves at {speed:.3f} m/s > {REST_SPEED_M_S} m/s")
        support = job.support or job.target
        problem = (
            _inside(world, job.obj, support)
            if job.relation == "inside"
            else _stands_on(world, job.obj, support)
        )
        if problem:
            reasons.append(problem)
    return SuccessReport(not reasons, tuple(reasons))


# ------------------------------------------------------------------------- running
@dataclass(frozen=True)
class StepRecord:
    """What happened to one plan step."""

    index: int
    label: str
    start_s: float
    duration_s: float
    status: str


class EpisodeHook:
    """Observer of a :class:`PlanRunner`; subclass and override what you need.

    ``on_tick`` runs before every motion tick (inject faults, compute a scene graph, stop the
    motion); ``on_step_end`` after each completed step. Setting ``runner.abort`` ends the run.
    """

    def on_tick(self, runner: PlanRunner) -> None:
        """Called before each control tick."""

    def on_step_end(self, runner: PlanRunner) -> None:
        """Called after a plan step finished (done or stopped)."""


class PlanRunner:
    """Executes a plan step by step, one motion at a time, ticking hooks.

    Attributes:
        world, plan, arms: The world, the plan, one :class:`Arm` per robot.
        step_index, motion: The step being executed and its motion.
        records: One :class:`StepRecord` per finished step.
        abort: Set by a hook to end the run after the current tick.
    """

    def __init__(self, world: World, plan: Sequence[PlanStep]) -> None:
        self.world = world
        self.plan = list(plan)
        self.arms = {r: Arm(world, r) for r in world.layout.robots}
        self.step_index = -1
        self.motion: Motion | None = None
        self.records: list[StepRecord] = []
        self.abort = False

    def run(self, hooks: Sequence[EpisodeHook] = (), max_step_s: float = 30.0) -> None:
        """Run all steps (or until a hook aborts or a motion is stopped)."""
        for index, step in enumerate(self.plan):
            self.step_index = index
            self.motion = step.make(self.arms[step.robot])
            start_s = self.world.time_s
            while True:
                for hook in hooks:
                    hook.on_tick(self)
                if self.motion.tick():
                    break
                self.world.step_control()
                if self.abort:
                    self.motion.stop()
                if self.motion.elapsed_s > max_step_s:
                    raise TimeoutError(
                        f"Step {index} ({step.label}) did not finish within {max_step_s} s"
                    )
            self.records.append(
                StepRecord(
                    index, step.label, start_s, self.world.time_s - start_s, self.motion.status
                )
            )
            for hook in hooks:
                hook.on_step_end(self)
            if self.abort or self.motion.status == "stopped":
                self.abort = True
                return

    def hold_all(self, duration_s: float, hooks: Sequence[EpisodeHook] = ()) -> None:
        """Every arm holds its position for ``duration_s``."""
        for arm in self.arms.values():
            arm.command()
        end = self.world.time_s + duration_s - 1e-9
        while self.world.time_s < end:
            for hook in hooks:
                hook.on_tick(self)
            self.world.step_control()


@dataclass(frozen=True)
class EpisodeResult:
    """Outcome of one episode.

    Attributes:
        task, seed: What was run.
        success: Task success after settling (see :func:`check_success`).
        reasons: Why the success check failed (empty on success).
        sim_time_s: Simulated time at the end.
        wall_s: Wall-clock time of the run.
        steps: One record per executed plan step.
        final_qpos: qpos at the end (for determinism checks).
        detections: Faults detected (episodes with detection only).
        faults: Faults injected (episodes with faults only).
    """

    task: str
    seed: int
    success: bool
    reasons: tuple[str, ...]
    sim_time_s: float
    wall_s: float
    steps: tuple[StepRecord, ...]
    final_qpos: np.ndarray = field(repr=False)
    detections: tuple[Detection, ...] = ()
    faults: tuple[FaultEvent, ...] = ()


def run_nominal(task: str, seed: int) -> EpisodeResult:
    """Run ``task``'s nominal plan (no fault) from the initial state of ``seed``."""
    wall0 = time.perf_counter()
    world = make_world(task, seed)
    runner = PlanRunner(world, nominal_plan(world, task))
    runner.run()
    runner.hold_all(SETTLE_S)
    report = check_success(world, task)
    return EpisodeResult(
        task=task,
        seed=seed,
        success=report.success,
        reasons=report.reasons,
        sim_time_s=world.time_s,
        wall_s=time.perf_counter() - wall0,
        steps=tuple(runner.records),
        final_qpos=world.data.qpos.copy(),
    )
