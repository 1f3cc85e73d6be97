"""The paper's success criterion of each task (Sec. V-A) on the current physics state."""

from __future__ import annotations

from dataclasses import dataclass

from gocfdr_des.world.geometry import body_speed_m_s
from gocfdr_des.world.task.predicates import is_held, why_not_related
from gocfdr_des.world.task.specs import task_spec
from gocfdr_des.world.world import World

__all__ = ["REST_SPEED_M_S", "SETTLE_S", "SuccessReport", "check_success"]

SETTLE_S = 1.0
"""Arms hold this long after the plan before success is checked."""
REST_SPEED_M_S = 0.02
"""An object is resting when its speed is below this."""


@dataclass(frozen=True)
class SuccessReport:
    """Outcome of a task's success check; ``reasons`` says what failed."""

    success: bool
    reasons: tuple[str, ...] = ()


def check_success(world: World, task: str) -> SuccessReport:
    """The paper's success criterion of ``task`` on the current state.

    - sorting: every workpiece inside the container of its colour;
    - packing: every item inside the bin's walls, resting on its floor;
    - palletising: large on the pallet, medium on large, small on medium (larger below),
      each tilted less than :data:`~gocfdr_des.world.task.predicates.MAX_TILT_RAD`.

    In all tasks every item must also be released and resting (speed below
    :data:`REST_SPEED_M_S`).
    """
    reasons: list[str] = []
    for job in task_spec(task).placements:
        if is_held(world, job.obj):
            reasons.append(f"{job.obj} is still grasped")
        speed = body_speed_m_s(world.model, world.data, world.body_id(job.obj))
        if speed > REST_SPEED_M_S:
            reasons.append(f"{job.obj} moves at {speed:.3f} m/s > {REST_SPEED_M_S} m/s")
        problem = why_not_related(world, job.obj, job.relation, job.support_body)
        if problem:
            reasons.append(problem)
    return SuccessReport(not reasons, tuple(reasons))
