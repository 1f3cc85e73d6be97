"""Nominal plans of the tasks: ordered (robot, motion) steps with their expected triplets.

A plan is an ordered list of :class:`PlanStep` (robot, motion), executed one motion at a time
by a :class:`~gocfdr_des.world.runner.PlanRunner`; two-arm tasks alternate the arms and send
each arm back to its rest pose before the other one moves, so the arms never share the
workspace at the same time. Every step declares the triplets the scene graph must contain
after it completes (paper Sec. III-C: e.g. ``(large parcel, grasped by, left robot)`` after
a pick).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import mujoco
import numpy as np

from gocfdr_des.world.control import Arm, Motion, MoveTo, Pick, Place
from gocfdr_des.world.ik import ToolPose
from gocfdr_des.world.robot import HOME_QPOS_RAD
from gocfdr_des.world.task.predicates import half_height_m, support_top_z_m
from gocfdr_des.world.task.specs import task_spec
from gocfdr_des.world.triplets import Triplet, caption_of
from gocfdr_des.world.world import World

__all__ = ["ActionKind", "PlanStep", "nominal_plan", "rest_pose"]

ActionKind = Literal["pick", "place", "retreat"]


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
        half = half_height_m(world, job.obj)
        target = (base[0] + job.slot_xy_m[0], base[1] + job.slot_xy_m[1], floor + half)
        if job.relation == "standing on":  # the next item stacks on this one
            stack_top[job.target] = floor + 2 * half
        support = job.support_body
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
