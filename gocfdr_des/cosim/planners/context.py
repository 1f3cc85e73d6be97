"""The recovery-planner interface (paper Sec. III-C, IV-D): context, proposal, protocol.

After a detection the robot is stopped and a :class:`RecoveryPlanner` proposes what to do
(the paper's fine-tuned SLM; the task-level
:class:`~gocfdr_des.cosim.planners.symbolic.SymbolicReplanner` and the motion-level
:class:`~gocfdr_des.cosim.planners.waypoint.WaypointReplanner` stand in for it).

A :class:`Proposal` carries executable :class:`~gocfdr_des.world.task.plans.PlanStep` s (built
with the :mod:`~gocfdr_des.world.control` motions like
:func:`~gocfdr_des.world.task.plans.nominal_plan`) and the structured text a model would emit.
:func:`recovery_plan` joins it with the rest of the nominal plan for a
:class:`~gocfdr_des.world.runner.PlanRunner`; every step of it first syncs its
:class:`~gocfdr_des.world.control.Arm` with the grasp welds active in the world, so a
fresh runner (fresh arms) takes over an object held at the stop correctly.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Literal, Protocol

import numpy as np

from gocfdr_des.cosim.fault_detection import Detection
from gocfdr_des.world.control import Arm, Motion
from gocfdr_des.world.ik import ToolPose
from gocfdr_des.world.task.plans import PlanStep
from gocfdr_des.world.task.specs import task_spec
from gocfdr_des.world.twin import held_objects
from gocfdr_des.world.world import World

if TYPE_CHECKING:
    from gocfdr_des.world.runner import PlanRunner

__all__ = [
    "Proposal",
    "RecoveryContext",
    "RecoveryPlanner",
    "adopt_grasp_state",
    "adopting",
    "check_robot",
    "context_at_stop",
    "recovery_plan",
    "tcp_pose",
]


@dataclass(frozen=True)
class RecoveryContext:
    """What a recovery planner is told about a stopped fault (paper Sec. III-C).

    Attributes:
        task: Task name (see :data:`~gocfdr_des.world.task.specs.TASK_NAMES`).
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
        resume_only: The answer to a false alarm: the plan resumes at ``resume_step`` and
            no fault's timeline is touched.
    """

    steps: tuple[PlanStep, ...]
    output_text: str
    resume_step: int
    waypoints_m: tuple[np.ndarray, ...] = ()
    feasible: bool = True
    resume_only: bool = False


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


def adopting(make: Callable[[Arm], Motion]) -> Callable[[Arm], Motion]:
    """``make`` preceded by :func:`adopt_grasp_state` of the arm it is given."""

    def adopt_then_make(arm: Arm) -> Motion:
        adopt_grasp_state(arm)
        return make(arm)

    return adopt_then_make


def recovery_plan(proposal: Proposal, plan: Sequence[PlanStep]) -> list[PlanStep]:
    """The proposal's steps followed by the nominal plan from ``proposal.resume_step``.

    Every step syncs its arm with the active grasp welds first (see
    :func:`adopt_grasp_state`), so the list runs correctly in a fresh
    :class:`~gocfdr_des.world.runner.PlanRunner`.
    """
    if not proposal.feasible:
        raise ValueError(f"The proposal is infeasible: {proposal.output_text}")
    if not 0 <= proposal.resume_step <= len(plan):
        raise ValueError(
            f"Resume step {proposal.resume_step} is outside the plan of {len(plan)} steps"
        )
    rest = [replace(s, make=adopting(s.make)) for s in plan[proposal.resume_step :]]
    return list(proposal.steps) + rest


def tcp_pose(world: World, robot: str) -> ToolPose:
    """The measured TCP pose of ``robot``."""
    handles = world.robots[robot]
    rot = world.data.site_xmat[handles.tcp_site].reshape(3, 3)
    return ToolPose.at(
        world.data.site_xpos[handles.tcp_site], float(np.arctan2(rot[1, 0], rot[0, 0]))
    )


def check_robot(world: World, robot: str) -> None:
    """Raise ValueError if the world's scene has no robot ``robot``."""
    if robot not in world.robots:
        raise ValueError(
            f"Scene {world.layout.name!r} has no robot {robot!r}; robots: {', '.join(world.robots)}"
        )
