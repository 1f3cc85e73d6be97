"""Two-way fault recovery behind a planner interface (paper Sec. III-C, IV-D), physics only.

After a detection the robot is stopped and a :class:`RecoveryPlanner` proposes what to do
(the paper's fine-tuned SLM; a language model replaces the planners here later):

- task level, :class:`SymbolicReplanner`: symbolic high-level actions (``pick``, ``place``,
  ``retreat``) that bring every object the task needs by now back where the task needs it
  (re-grasp a dropped or misplaced item, restore a stacking order), then the nominal plan
  resumes at :attr:`Proposal.resume_step`;
- motion level, :class:`WaypointReplanner`: fine-grained TCP waypoints around the obstacle
  (the human), verified in a :class:`~gocfdr_des.cosim.twin.DigitalTwin` and refined with its
  feedback until valid; then the interrupted motion is resumed.

A :class:`Proposal` carries executable :class:`~gocfdr_des.cosim.tasks.PlanStep` s (built with
the :mod:`~gocfdr_des.cosim.physics.control` motions like
:func:`~gocfdr_des.cosim.tasks.nominal_plan`)
and the structured text a model would emit. :func:`recovery_plan` joins it with the rest of
the nominal plan for a :class:`~gocfdr_des.cosim.tasks.PlanRunner`; every step of it first
syncs its :class:`~gocfdr_des.cosim.physics.control.Arm` with the grasp welds active in the
world, so
a fresh runner (fresh arms) takes over an object held at the stop correctly.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Literal, Protocol

import mujoco
import numpy as np

from gocfdr_des.cosim.detection import Detection
from gocfdr_des.cosim.physics.control import (
    APPROACH_HEIGHT_M,
    Arm,
    GraspSpec,
    Motion,
    MoveTo,
    Pick,
    Place,
)
from gocfdr_des.cosim.physics.ik import ToolPose
from gocfdr_des.cosim.physics.robot import GRIPPER_CLOSED_CTRL
from gocfdr_des.cosim.physics.scenes import HUMAN_HAND_BODY
from gocfdr_des.cosim.physics.world import World
from gocfdr_des.cosim.tasks import (
    Placement,
    PlanRunner,
    PlanStep,
    _inside,
    _stands_on,
    rest_pose,
    task_spec,
)
from gocfdr_des.cosim.triplets import Triplet, caption_of
from gocfdr_des.cosim.twin import (
    DEFAULT_OBSTACLES,
    GRIPPER_RADIUS_M,
    REACH_M,
    TABLE_BODY,
    arm_base_m,
    body_box_m,
    held_objects,
    relevant_bodies,
    table_top_z_m,
)

__all__ = [
    "CLEARANCE_STEP_M",
    "MAX_CLEARANCE_M",
    "MIN_CLEARANCE_M",
    "Proposal",
    "RecoveryContext",
    "RecoveryInfeasibleError",
    "RecoveryPlanner",
    "SymbolicReplanner",
    "WaypointReplanner",
    "adopt_grasp_state",
    "context_at_stop",
    "recovery_plan",
]

AT_REST_TOL_M = 0.03
"""An arm whose TCP is farther than this from its rest pose is out in the workspace."""
FELL_OFF_MARGIN_M = 0.05
"""An object whose bottom is this far below the table top fell off the table."""
SLOT_MARGIN_M = 0.01
"""Margin around an item's footprint at its place target (its slot)."""
ASIDE_GAP_M = 0.04
"""Free gap around an item set aside on the table."""
ASIDE_GRID_M = 0.02
"""Spacing of the candidate spots for setting an item aside."""
ASIDE_MIN_RADIUS_M = 0.3
"""Aside spots stay this far (horizontally) from every arm base..."""
ASIDE_MAX_RADIUS_M = 0.65
"""... and within this of the base of the arm that sets the item down."""
TABLE_EDGE_MARGIN_M = 0.06
"""Aside spots keep the item this far inside the table edge."""
MIN_CLEARANCE_M = 0.02
"""Lower end of the uniform clearance drawn by :class:`WaypointReplanner`."""
MAX_CLEARANCE_M = 0.25
"""Upper end of that draw."""
CLEARANCE_STEP_M = 0.03
"""Clearance added per twin feedback, on top of the reported penetration depth."""
REACH_MARGIN_M = 0.03
""":class:`WaypointReplanner` keeps its waypoints this much inside the arm's reach."""

_DEPTH_RE = re.compile(r"passes (\d+(?:\.\d+)?) m inside")
_BELOW_RE = re.compile(r"(\d+(?:\.\d+)?) m below the table top")


# ----------------------------------------------------------------------- interface
@dataclass(frozen=True)
class RecoveryContext:
    """What a recovery planner is told about a stopped fault (paper Sec. III-C).

    Attributes:
        task: Task name (see :data:`~gocfdr_des.cosim.tasks.TASK_NAMES`).
        level: ``task`` or ``motion``.
        detection: The detection that stopped the robot.
        robot: The robot to recover with (motion level), or the arm that was moving when
            the stop arrived (task level; each object is then handled by its assigned arm).
        interrupted_step: Plan index of the step executing, or just completed, at the stop.
        plan: The nominal plan.
        goal_m: End point of the interrupted motion's segment at the stop
            (``motion.current_goal_m()``); needed at motion level.
    """

    task: str
    level: Literal["task", "motion"]
    detection: Detection
    robot: str
    interrupted_step: int
    plan: Sequence[PlanStep]
    goal_m: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        task_spec(self.task)  # raises on an unknown task
        if self.level not in ("task", "motion"):
            raise ValueError(f"Recovery level {self.level!r} must be 'task' or 'motion'")
        if not 0 <= self.interrupted_step < len(self.plan):
            raise ValueError(
                f"Interrupted step {self.interrupted_step} is outside the plan of "
                f"{len(self.plan)} steps"
            )
        if self.goal_m is not None and (
            len(self.goal_m) != 3 or not all(math.isfinite(v) for v in self.goal_m)
        ):
            raise ValueError(f"goal_m {self.goal_m!r} must be a finite (x, y, z) in metres")


@dataclass(frozen=True)
class Proposal:
    """A recovery proposal.

    Attributes:
        steps: Motions to execute before the nominal plan resumes.
        output_text: The structured JSON a model would emit (``{"plan": [...]}`` at task
            level, ``{"waypoints": [[x, y, z, gripper], ...]}`` at motion level).
        resume_step: Plan index the nominal plan resumes from after ``steps``.
        waypoints_m: The TCP waypoints (motion level; empty at task level).
        feasible: False when the planner found no recovery (``steps`` is then empty and
            ``output_text`` says why); the recovery fails.
    """

    steps: tuple[PlanStep, ...]
    output_text: str
    resume_step: int
    waypoints_m: tuple[np.ndarray, ...] = ()
    feasible: bool = True


class RecoveryPlanner(Protocol):
    """Proposes a recovery; ``feedback`` holds the twin's messages on earlier proposals."""

    def propose(
        self,
        world: World,
        context: RecoveryContext,
        feedback: Sequence[str],
        rng: np.random.Generator,
    ) -> Proposal:
        """One proposal for ``context`` in ``world``'s current state."""
        ...


def context_at_stop(
    runner: PlanRunner, task: str, detection: Detection, robot: str | None = None
) -> RecoveryContext:
    """The context of a runner whose motion was just stopped on ``detection``.

    ``robot`` defaults to the robot of the interrupted step; ``goal_m`` is the stopped
    motion's segment goal.
    """
    if runner.motion is None or not 0 <= runner.step_index < len(runner.plan):
        raise ValueError("The runner has not executed any step yet; nothing was interrupted")
    step = runner.plan[runner.step_index]
    goal = tuple(float(v) for v in runner.motion.current_goal_m())
    return RecoveryContext(
        task=task,
        level=detection.level,
        detection=detection,
        robot=robot or step.robot,
        interrupted_step=runner.step_index,
        plan=list(runner.plan),
        goal_m=(goal[0], goal[1], goal[2]),
    )


def adopt_grasp_state(arm: Arm) -> None:
    """Make ``arm.held_object`` agree with the grasp welds active in the world.

    A weld that holds an object on this arm's hand is re-attached through the arm (at the
    object's current relative pose, so nothing moves); an arm that believes it holds an
    object whose weld is off forgets it.
    """
    held = held_objects(arm.world).get(arm.name)
    if held is not None and arm.held_object != held:
        arm.grasp(held)
    elif held is None and arm.held_object is not None:
        arm.release()


def _adopting(make: Callable[[Arm], Motion]) -> Callable[[Arm], Motion]:
    def adopt_then_make(arm: Arm) -> Motion:
        adopt_grasp_state(arm)
        return make(arm)

    return adopt_then_make


def recovery_plan(proposal: Proposal, plan: Sequence[PlanStep]) -> list[PlanStep]:
    """The proposal's steps followed by the nominal plan from ``proposal.resume_step``.

    Every step syncs its arm with the active grasp welds first (see
    :func:`adopt_grasp_state`), so the list runs correctly in a fresh
    :class:`~gocfdr_des.cosim.tasks.PlanRunner`.
    """
    if not proposal.feasible:
        raise ValueError(f"The proposal is infeasible: {proposal.output_text}")
    if not 0 <= proposal.resume_step <= len(plan):
        raise ValueError(
            f"Resume step {proposal.resume_step} is outside the plan of {len(plan)} steps"
        )
    rest = [replace(s, make=_adopting(s.make)) for s in plan[proposal.resume_step :]]
    return list(proposal.steps) + rest


# ------------------------------------------------------------------------ helpers
def _tcp_pose(world: World, robot: str) -> ToolPose:
    handles = world.robots[robot]
    rot = world.data.site_xmat[handles.tcp_site].reshape(3, 3)
    return ToolPose.at(
        world.data.site_xpos[handles.tcp_site], float(np.arctan2(rot[1, 0], rot[0, 0]))
    )


def _check_robot(world: World, robot: str) -> None:
    if robot not in world.robots:
        raise ValueError(
            f"Scene {world.layout.name!r} has no robot {robot!r}; robots: {', '.join(world.robots)}"
        )


def _resume_after_motion_stop(world: World, plan: Sequence[PlanStep], index: int) -> int:
    """Where the nominal plan resumes once the stopped step ``index`` is dealt with.

    A pick whose object is already held, or a place whose object is already released,
    achieved its effect: resume after it. Otherwise (and for retreats) redo it.
    """
    step = plan[index]
    holder = {obj: r for r, obj in held_objects(world).items()}
    if step.action == "pick" and holder.get(step.obj or "") == step.robot:
        return index + 1
    if step.action == "place" and holder.get(step.obj or "") != step.robot:
        return index + 1
    return index


def _body_frame_box_m(world: World, body: str) -> tuple[np.ndarray, np.ndarray]:
    """Centre and half-size of ``body``'s collision geoms in the body frame."""
    model = world.model
    geoms = np.flatnonzero(
        (model.geom_bodyid == world.body_id(body))
        & ((model.geom_contype != 0) | (model.geom_conaffinity != 0))
    )
    if geoms.size == 0:
        raise ValueError(f"Body {body!r} has no collision geometry")
    lows, highs = [], []
    rot = np.empty(9)
    for g in geoms:
        mujoco.mju_quat2Mat(rot, model.geom_quat[g])
        r = rot.reshape(3, 3)
        centre = model.geom_pos[g] + r @ model.geom_aabb[g, :3]
        half = np.abs(r) @ model.geom_aabb[g, 3:]
        lows.append(centre - half)
        highs.append(centre + half)
    lo, hi = np.min(lows, axis=0), np.max(highs, axis=0)
    return (lo + hi) / 2.0, (hi - lo) / 2.0


def _box_at(
    centre_b: np.ndarray, half_b: np.ndarray, pos_m: np.ndarray, yaw_rad: float
) -> tuple[np.ndarray, np.ndarray]:
    """World AABB of a body-frame box with the body upright at ``pos_m``, yawed."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    centre = np.asarray(pos_m) + rz @ centre_b
    half = np.abs(rz) @ half_b
    return centre - half, centre + half


def _xy_overlap(
    a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray], margin_m: float = 0.0
) -> bool:
    return bool(np.all(a[0][:2] - margin_m < b[1][:2]) and np.all(b[0][:2] - margin_m < a[1][:2]))


# ---------------------------------------------------------------- task-level replan
class RecoveryInfeasibleError(RuntimeError):
    """No recovery exists (an object fell off the table or is out of every arm's reach)."""


@dataclass(frozen=True)
class _Job:
    """One placement of the task with its nominal place target (from the nominal plan)."""

    index: int
    placement: Placement
    target_m: np.ndarray
    yaw_rad: float
    grasp: GraspSpec
    place_step: int

    @property
    def obj(self) -> str:
        return self.placement.obj

    @property
    def support(self) -> str:
        return self.placement.support or self.placement.target


@dataclass(frozen=True)
class _Dest:
    """Where a move puts an object: its nominal target or a spot aside on the table."""

    pos_m: np.ndarray
    yaw_rad: float
    relation: str
    support: str
    aside: bool


def _jobs(world: World, task: str, plan: Sequence[PlanStep]) -> list[_Job]:
    """The task's placements with the targets of the plan's place motions."""
    arms = {r: Arm(world, r) for r in world.robots}
    places: dict[str, tuple[int, Place]] = {}
    for i, step in enumerate(plan):
        if step.action == "place" and step.obj is not None:
            motion = step.make(arms[step.robot])
            if isinstance(motion, Place):
                places[step.obj] = (i, motion)
    jobs = []
    for k, placement in enumerate(task_spec(task).placements):
        if placement.obj not in places:
            raise ValueError(f"The plan has no place step for {placement.obj!r}")
        i, motion = places[placement.obj]
        jobs.append(
            _Job(
                k,
                placement,
                np.asarray(motion.target_pos_m, dtype=float),
                motion.target_yaw_rad,
                motion.grasp_spec,
                i,
            )
        )
    return jobs


class _TaskRecovery:
    """Builds one task-level recovery on a symbolic copy of the scene state."""

    def __init__(self, world: World, context: RecoveryContext) -> None:
        self.world = world
        self.ctx = context
        self.layout = world.layout
        self.jobs = _jobs(world, context.task, context.plan)
        self.job_of = {j.obj: j for j in self.jobs}
        self.multi_arm = len(self.layout.robots) > 1
        self.table_z_m = table_top_z_m(world)
        self.table_box_m = body_box_m(world, TABLE_BODY)
        self.bases_m = {r: arm_base_m(world, r) for r in world.robots}
        self.holder = {obj: r for r, obj in held_objects(world).items()}
        self.human_held = self._human_held()
        self.shape = {o: _body_frame_box_m(world, o) for o in self.layout.objects}
        self.box = {o: body_box_m(world, o) for o in self.layout.objects}
        self.fixture_boxes = [body_box_m(world, f) for f in self.layout.fixtures if f != TABLE_BODY]
        self.in_place = self._initial_in_place()
        self.away = {
            r
            for r in world.robots
            if self.multi_arm
            and np.linalg.norm(np.subtract(_tcp_pose(world, r).pos_m, rest_pose(world, r).pos_m))
            > AT_REST_TOL_M
        }
        self.last_job = self._job_index_of_step(context.interrupted_step)
        self.moved: dict[str, np.ndarray] = {}
        self.steps: list[PlanStep] = []
        self.actions: list[dict[str, object]] = []
        self._busy: set[str] = set()

    # ---------------------------------------------------------------- state
    def _human_held(self) -> set[str]:
        human = self.world.body_id(HUMAN_HAND_BODY)
        model = self.world.model
        return {
            model.body(int(model.eq_obj2id[w])).name
            for w in self.world.active_welds()
            if int(model.eq_obj1id[w]) == human
        }

    def _initial_in_place(self) -> dict[str, bool]:
        ok: dict[str, bool] = {}
        for job in self.jobs:
            p = job.placement
            if job.obj in self.holder or job.obj in self.human_held:
                ok[job.obj] = False
                continue
            support = job.support
            problem = (
                _inside(self.world, job.obj, support)
                if p.relation == "inside"
                else _stands_on(self.world, job.obj, support)
            )
            ok[job.obj] = problem is None and ok.get(support, True)
        return ok

    def _slot(self, job: _Job) -> tuple[np.ndarray, np.ndarray]:
        centre_b, half_b = self.shape[job.obj]
        lo, hi = _box_at(centre_b, half_b, job.target_m, job.yaw_rad)
        return lo - SLOT_MARGIN_M, hi + SLOT_MARGIN_M

    def _chain(self, job: _Job) -> set[str]:
        """Objects below ``job``'s slot in its stack (its support, the support's, ...)."""
        chain, support = set(), job.placement.support
        while support is not None and support in self.job_of:
            chain.add(support)
            support = self.job_of[support].placement.support
        return chain

    def _blockers(self, job: _Job) -> list[str]:
        slot, chain = self._slot(job), self._chain(job)
        return [
            o
            for o in self.layout.objects
            if o != job.obj
            and o not in chain
            and not self.in_place.get(o, False)
            and _xy_overlap(self.box[o], slot)
        ]

    def _on_top_of(self, obj: str) -> list[str]:
        lo, hi = self.box[obj]
        return [
            o
            for o in self.layout.objects
            if o != obj
            and o not in self.holder
            and _xy_overlap(self.box[o], (lo, hi), margin_m=-0.005)
            and abs(self.box[o][0][2] - hi[2]) < 0.02
        ]

    # ------------------------------------------------------------ feasibility
    def _reaches(self, robot: str, pos_m: np.ndarray) -> bool:
        above = np.asarray(pos_m) + np.array([0.0, 0.0, APPROACH_HEIGHT_M])
        return float(np.linalg.norm(above - self.bases_m[robot])) <= REACH_M

    def _check_reachable(self, obj: str) -> None:
        if obj in self.human_held:
            raise RecoveryInfeasibleError(f"{obj} is held by the human, out of every arm's reach")
        lo = self.box[obj][0]
        if lo[2] < self.table_z_m - FELL_OFF_MARGIN_M:
            raise RecoveryInfeasibleError(
                f"{obj} fell off the table (bottom at z={lo[2]:.3f} m, table top at "
                f"{self.table_z_m:.3f} m): outside every arm's workspace"
            )

    def _robot_for(self, obj: str, dest_m: np.ndarray) -> str:
        if obj in self.holder:
            return self.holder[obj]
        self._check_reachable(obj)
        pos = self.world.body_pos_m(obj) if obj not in self.moved else self.moved[obj]
        assigned = self.job_of[obj].placement.robot if obj in self.job_of else None
        order = ([assigned] if assigned else []) + [r for r in self.layout.robots if r != assigned]
        for robot in order:
            if self._reaches(robot, pos) and self._reaches(robot, dest_m):
                return robot
        raise RecoveryInfeasibleError(
            f"{obj} at ({pos[0]:.3f}, {pos[1]:.3f}, {pos[2]:.3f}) m is outside the reach of "
            f"every arm ({REACH_M} m)"
        )

    # ---------------------------------------------------------------- planning
    def plan(self) -> tuple[list[PlanStep], list[dict[str, object]], int]:
        """Steps, their JSON actions and the resume index."""
        index = self.ctx.interrupted_step
        step = self.ctx.plan[index]
        due = [j for j in self.jobs if j.index <= self.last_job]
        for obj in list(self.holder):  # an object in a gripper goes down first
            self._relocate(obj, avoid=None)
        for job in due:
            self._ensure(job)
        if step.action == "retreat":
            robot_away = step.robot in self.away
            resume = index if robot_away else index + 1
        else:
            resume = self.jobs[self.last_job].place_step + 1
        self._finish(resume)
        return self.steps, self.actions, resume

    def _job_index_of_step(self, index: int) -> int:
        for i in range(index, -1, -1):
            obj = self.ctx.plan[i].obj
            if obj is not None and obj in self.job_of:
                return self.job_of[obj].index
        return -1

    def _ready(self, job: _Job) -> bool:
        support = job.placement.support
        return support is None or self.in_place.get(support, False)

    def _ensure(self, job: _Job) -> None:
        if self.in_place[job.obj]:
            return
        support = job.placement.support
        if support is not None and support in self.job_of:
            self._ensure(self.job_of[support])
        self._busy.add(job.obj)
        slot = self._slot(job)
        for _ in self.layout.objects:  # each relocation takes one blocker out of the slot
            blockers = self._blockers(job)
            if not blockers:
                break
            self._relocate(blockers[0], avoid=slot)
        self._clear_top(job.obj)
        self._move(job.obj, self._target_dest(job))
        self.in_place[job.obj] = True
        self._busy.discard(job.obj)

    def _relocate(self, obj: str, avoid: tuple[np.ndarray, np.ndarray] | None) -> None:
        """Move ``obj`` out of the way: to its own target if it is due and ready there
        (and that is not the slot being cleared), else aside on the table."""
        if obj in self._busy:
            raise RecoveryInfeasibleError(f"Cyclic dependency while moving {obj}")
        job = self.job_of.get(obj)
        if (
            job is not None
            and job.index <= self.last_job
            and self._ready(job)
            and (avoid is None or not _xy_overlap(self._slot(job), avoid))
            and not self._blockers(job)
        ):
            self._ensure(job)
            return
        self._busy.add(obj)
        self._clear_top(obj)
        robot = self.holder.get(obj) or (job.placement.robot if job else self.layout.robots[0])
        self._move(obj, self._aside_dest(obj, robot))
        self.in_place[obj] = False
        self._busy.discard(obj)

    def _target_dest(self, job: _Job) -> _Dest:
        return _Dest(job.target_m, job.yaw_rad, job.placement.relation, job.support, False)

    def _aside_dest(self, obj: str, robot: str) -> _Dest:
        """The free table spot reachable by ``robot`` nearest to ``obj`` (yaw 0)."""
        centre_b, half_b = self.shape[obj]
        table_lo, table_hi = self.table_box_m
        lo_xy = table_lo[:2] + TABLE_EDGE_MARGIN_M + half_b[:2] - centre_b[:2]
        hi_xy = table_hi[:2] - TABLE_EDGE_MARGIN_M - half_b[:2] - centre_b[:2]
        gx, gy = np.meshgrid(
            np.arange(lo_xy[0], hi_xy[0], ASIDE_GRID_M), np.arange(lo_xy[1], hi_xy[1], ASIDE_GRID_M)
        )
        spots = np.stack([gx.ravel(), gy.ravel()], axis=1)
        ok = np.ones(len(spots), dtype=bool)
        for name, base in self.bases_m.items():
            dist = np.linalg.norm(spots - base[:2], axis=1)
            ok &= dist >= ASIDE_MIN_RADIUS_M
            if name == robot:
                ok &= dist <= ASIDE_MAX_RADIUS_M
        taken = [self.box[o] for o in self.layout.objects if o != obj]
        taken += self.fixture_boxes + [self._slot(j) for j in self.jobs]
        for t_lo, t_hi in taken:  # the item's footprint at a spot must not touch a taken box
            s_lo = spots + centre_b[:2] - half_b[:2] - ASIDE_GAP_M
            s_hi = spots + centre_b[:2] + half_b[:2] + ASIDE_GAP_M
            ok &= ~np.all((s_lo < t_hi[:2]) & (t_lo[:2] < s_hi), axis=1)
        if not ok.any():
            raise RecoveryInfeasibleError(f"No free spot on the table to set {obj} aside")
        current = self.moved.get(obj, self.world.body_pos_m(obj))
        best = spots[ok][int(np.argmin(np.linalg.norm(spots[ok] - current[:2], axis=1)))]
        z = self.table_z_m - (centre_b[2] - half_b[2]) + 0.002
        return _Dest(np.array([best[0], best[1], z]), 0.0, "standing on", TABLE_BODY, True)

    def _clear_top(self, obj: str) -> None:
        """Relocate whatever rests on ``obj`` before ``obj`` is grasped."""
        if obj in self.holder:
            return
        for _ in self.layout.objects:
            on_top = self._on_top_of(obj)
            if not on_top:
                return
            self._relocate(on_top[0], avoid=None)

    def _move(self, obj: str, dest: _Dest) -> None:
        """Pick ``obj`` (unless held) and place it at ``dest`` (nothing rests on it)."""
        robot = self._robot_for(obj, dest.pos_m)
        if obj not in self.holder:
            self._pick(robot, obj)
        self._place(robot, obj, dest)

    # ---------------------------------------------------------------- emission
    def _emit(self, step: PlanStep, action: dict[str, object]) -> None:
        if self.multi_arm and step.action != "retreat":
            for other in sorted(self.away - {step.robot}):
                self._retreat(other)
            self.away = {step.robot}
        self.steps.append(step)
        self.actions.append(action)

    def _retreat(self, robot: str) -> None:
        rest = rest_pose(self.world, robot)
        self.steps.append(
            PlanStep(robot, "retreat", None, _adopting(lambda arm, p=rest: MoveTo(arm, target=p)))
        )
        self.actions.append({"robot": robot, "action": "retreat"})
        self.away.discard(robot)

    def _pick(self, robot: str, obj: str) -> None:
        grasp = task_spec(self.ctx.task).grasps[obj]
        triplet = Triplet(
            caption_of(obj, self.layout), "grasped by", caption_of(robot, self.layout)
        )
        step = PlanStep(
            robot,
            "pick",
            obj,
            _adopting(lambda arm, o=obj, g=grasp: Pick(arm, obj=o, grasp_spec=g)),
            (triplet,),
        )
        self._emit(step, {"robot": robot, "action": "pick", "object": obj})
        self.holder[obj] = robot

    def _place(self, robot: str, obj: str, dest: _Dest) -> None:
        grasp = task_spec(self.ctx.task).grasps[obj]
        target = (float(dest.pos_m[0]), float(dest.pos_m[1]), float(dest.pos_m[2]))
        triplet = Triplet(
            caption_of(obj, self.layout), dest.relation, caption_of(dest.support, self.layout)
        )
        step = PlanStep(
            robot,
            "place",
            obj,
            _adopting(
                lambda arm, o=obj, t=target, y=dest.yaw_rad, g=grasp: Place(
                    arm, obj=o, target_pos_m=t, target_yaw_rad=y, grasp_spec=g
                )
            ),
            (triplet,),
        )
        action: dict[str, object] = {
            "robot": robot,
            "action": "place",
            "object": obj,
            "target": dest.support,
        }
        if dest.aside:
            action["position"] = [round(v, 3) for v in target]
        self._emit(step, action)
        self.holder.pop(obj, None)
        self.moved[obj] = np.asarray(target)
        centre_b, half_b = self.shape[obj]
        self.box[obj] = _box_at(centre_b, half_b, np.asarray(target), dest.yaw_rad)

    def _finish(self, resume: int) -> None:
        if not self.multi_arm:
            return
        plan = self.ctx.plan
        next_robot = plan[resume].robot if resume < len(plan) else None
        for robot in sorted(self.away):
            if robot != next_robot:
                self._retreat(robot)


@dataclass(frozen=True)
class SymbolicReplanner:
    """Task-level recovery (paper Sec. III-C, IV-D): symbolic pick/place/retreat actions.

    From the physics state and the task spec it finds every placement due by the
    interrupted step whose object is not where the task needs it (dropped, landed off
    target, held, or stacked out of order) and re-grasps and re-places it at its nominal
    target, in the task's order; an object in a slot another item still needs, or on top of
    an item to be re-grasped, is first moved to its own target (when that is possible now)
    or set aside on the table. Each object is handled by its assigned arm (another arm if
    only that one reaches it); in two-arm tasks an arm retreats to rest before the other
    moves, like :func:`~gocfdr_des.cosim.tasks.nominal_plan`. The nominal plan then resumes
    after the interrupted job's place step (or at the interrupted retreat if that arm is not
    back at rest yet). Deterministic: ``feedback`` and ``rng`` are not used.

    An object that fell off the table, is held by the human or lies outside every arm's
    reach gives an infeasible proposal (no steps, ``feasible=False``).
    """

    def propose(
        self,
        world: World,
        context: RecoveryContext,
        feedback: Sequence[str] = (),
        rng: np.random.Generator | None = None,
    ) -> Proposal:
        """Recovery steps for ``context`` in ``world``'s current state."""
        _check_robot(world, context.robot)
        try:
            steps, actions, resume = _TaskRecovery(world, context).plan()
        except RecoveryInfeasibleError as err:
            text = json.dumps({"plan": [], "infeasible": str(err)})
            return Proposal((), text, context.interrupted_step, (), feasible=False)
        return Proposal(tuple(steps), json.dumps({"plan": actions}), resume)


# -------------------------------------------------------------- motion-level replan
@dataclass(frozen=True)
class WaypointReplanner:
    """Motion-level recovery (paper Sec. IV-D): TCP waypoints around the obstacle.

    The proposal is ``[retreat, above goal, goal]``: back away from the nearest obstacle
    (horizontally, by the clearance) and up to the obstacle's top plus the clearance, over to
    above the interrupted segment's goal at that height, then down to the goal if the goal is
    clear of the obstacles (by the clearance) and of the task-relevant bodies (by
    ``gripper_radius_m``); otherwise the resumed nominal motion makes the final approach.
    The clearance is drawn uniformly from ``[min_clearance_m, max_clearance_m]`` (proposals
    are stochastic like an SLM's, so an early one may be too tight); every twin feedback adds
    :data:`CLEARANCE_STEP_M` plus the penetration depth it reports. Waypoints stay
    :data:`REACH_MARGIN_M` inside the arm's reach; if the point above the goal does not, or
    the twin reported a reach violation, the proposal only retreats and waits there.

    The waypoints execute as :class:`~gocfdr_des.cosim.physics.control.MoveTo` motions at the
    current tool yaw; the gripper and a held object are kept. The nominal plan resumes at
    the interrupted step (after it, if a pick already holds its object or a place already
    released it).
    """

    obstacles: tuple[str, ...] = DEFAULT_OBSTACLES
    min_clearance_m: float = MIN_CLEARANCE_M
    max_clearance_m: float = MAX_CLEARANCE_M
    clearance_step_m: float = CLEARANCE_STEP_M
    gripper_radius_m: float = GRIPPER_RADIUS_M
    reach_m: float = REACH_M

    def __post_init__(self) -> None:
        if not 0.0 <= self.min_clearance_m <= self.max_clearance_m:
            raise ValueError(
                f"Clearance range [{self.min_clearance_m}, {self.max_clearance_m}] m must "
                "satisfy 0 <= min_clearance_m <= max_clearance_m"
            )
        if not self.obstacles:
            raise ValueError("WaypointReplanner needs at least one obstacle body")

    def clearance_m(self, feedback: Sequence[str], rng: np.random.Generator) -> float:
        """The clearance of the next proposal: a uniform draw plus the feedback's share."""
        extra = 0.0
        for text in feedback:
            depths = [float(d) for d in _DEPTH_RE.findall(text)]
            depths += [float(d) for d in _BELOW_RE.findall(text)]
            extra += self.clearance_step_m + (max(depths) if depths else 0.0)
        return float(rng.uniform(self.min_clearance_m, self.max_clearance_m)) + extra

    def propose(
        self,
        world: World,
        context: RecoveryContext,
        feedback: Sequence[str],
        rng: np.random.Generator,
    ) -> Proposal:
        """Waypoints for ``context`` (needs ``context.goal_m``) in ``world``'s state."""
        if context.goal_m is None:
            raise ValueError("Motion-level recovery needs context.goal_m (the segment goal)")
        robot = context.robot
        _check_robot(world, robot)
        clearance = self.clearance_m(feedback, rng)
        wait_only = any("reach" in text for text in feedback)
        tool = _tcp_pose(world, robot)
        tcp, goal = np.asarray(tool.pos_m), np.asarray(context.goal_m, dtype=float)
        base = arm_base_m(world, robot)
        boxes = {name: body_box_m(world, name) for name in self.obstacles}
        lo, hi = _nearest_box(boxes, tcp, goal)
        safe_z = float(hi[2]) + clearance
        away = tcp[:2] - (lo[:2] + hi[:2]) / 2.0
        if np.linalg.norm(away) < 1e-6:
            away = base[:2] - tcp[:2]
        away = away / max(float(np.linalg.norm(away)), 1e-9)
        retreat = np.array([*(tcp[:2] + clearance * away), max(tcp[2], safe_z)])
        waypoints = [self._within_reach(retreat, base)]
        above = np.array([goal[0], goal[1], max(goal[2], safe_z)])
        if not wait_only and np.linalg.norm(above - base) <= self.reach_m - REACH_MARGIN_M:
            waypoints.append(above)
            if np.linalg.norm(goal - above) > 1e-3 and self._goal_clear(
                world, robot, goal, boxes, clearance
            ):
                waypoints.append(goal)
        rounded = tuple(np.round(w, 3) for w in waypoints)
        closed = world.data.ctrl[world.robots[robot].gripper_actuator] > GRIPPER_CLOSED_CTRL / 2
        text = json.dumps(
            {"waypoints": [[*(round(float(v), 3) for v in w), int(closed)] for w in rounded]}
        )
        poses = [ToolPose.at(w, tool.yaw_rad) for w in rounded]
        steps = tuple(
            PlanStep(robot, "retreat", None, _adopting(lambda arm, p=p: MoveTo(arm, target=p)))
            for p in poses
        )
        resume = _resume_after_motion_stop(world, context.plan, context.interrupted_step)
        return Proposal(steps, text, resume, rounded)

    def _within_reach(self, point: np.ndarray, base: np.ndarray) -> np.ndarray:
        limit = self.reach_m - REACH_MARGIN_M
        offset = point - base
        dist = float(np.linalg.norm(offset))
        return point if dist <= limit else base + offset * (limit / dist)

    def _goal_clear(
        self,
        world: World,
        robot: str,
        goal: np.ndarray,
        obstacles: dict[str, tuple[np.ndarray, np.ndarray]],
        clearance: float,
    ) -> bool:
        held = held_objects(world).get(robot)
        if any(_point_box_distance_m(goal, *box) < clearance for box in obstacles.values()):
            return False
        return all(
            _point_box_distance_m(goal, *body_box_m(world, b)) >= self.gripper_radius_m
            for b in relevant_bodies(world)
            if b != held
        )


def _point_box_distance_m(point: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """Euclidean distance from ``point`` to the box (0 inside)."""
    return float(np.linalg.norm(np.maximum(0.0, np.maximum(lo - point, point - hi))))


def _nearest_box(
    boxes: dict[str, tuple[np.ndarray, np.ndarray]], tcp: np.ndarray, goal: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The box closest to the straight segment from ``tcp`` to ``goal``."""
    samples = tcp + np.linspace(0.0, 1.0, 21)[:, None] * (goal - tcp)
    return min(boxes.values(), key=lambda box: min(_point_box_distance_m(p, *box) for p in samples))
