"""The task role of the co-simulation: what the robots must achieve and how it is judged.

One concept per module: :mod:`.specs` (the three task specifications), :mod:`.plans`
(nominal plans of (robot, motion) steps), :mod:`.initial_state` (seeded initial-state
randomisation), :mod:`.predicates` (geometric predicates: held, inside, standing on) and
:mod:`.success` (the paper's success criterion). The public names are re-exported here.
"""

from gocfdr_des.world.task.initial_state import (
    INIT_JITTER_XY_M,
    INIT_JITTER_YAW_RAD,
    make_world,
    randomise_initial_state,
)
from gocfdr_des.world.task.plans import ActionKind, PlanStep, nominal_plan, rest_pose
from gocfdr_des.world.task.predicates import (
    MAX_TILT_RAD,
    SUPPORT_TOL_M,
    WALL_TOL_M,
    half_height_m,
    is_held,
    support_top_z_m,
    why_not_inside,
    why_not_related,
    why_not_standing_on,
)
from gocfdr_des.world.task.specs import TASK_NAMES, Placement, Relation, TaskSpec, task_spec
from gocfdr_des.world.task.success import REST_SPEED_M_S, SETTLE_S, SuccessReport, check_success

__all__ = [
    "INIT_JITTER_XY_M",
    "INIT_JITTER_YAW_RAD",
    "MAX_TILT_RAD",
    "REST_SPEED_M_S",
    "SETTLE_S",
    "SUPPORT_TOL_M",
    "TASK_NAMES",
    "WALL_TOL_M",
    "ActionKind",
    "Placement",
    "PlanStep",
    "Relation",
    "SuccessReport",
    "TaskSpec",
    "check_success",
    "half_height_m",
    "is_held",
    "make_world",
    "nominal_plan",
    "randomise_initial_state",
    "rest_pose",
    "support_top_z_m",
    "task_spec",
    "why_not_inside",
    "why_not_related",
    "why_not_standing_on",
]
