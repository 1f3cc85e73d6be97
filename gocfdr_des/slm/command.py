"""The structured task-level recovery command (paper Sec. IV-D): JSON schema, parsing, checks.

The command is the JSON the teacher (:class:`~gocfdr_des.cosim.planners.symbolic.SymbolicReplanner`)
emits, ``{"plan": [{"robot", "action", "object", "target", "position"?}, ...]}``: pick, place
and retreat actions on the scene's own body and robot names. :func:`command_schema` is its
JSON Schema for one scene (names as enums, so constrained decoding can only name what exists);
:func:`parse_command` turns a model's text into executable
:class:`~gocfdr_des.world.task.plans.PlanStep` s, and the digital twin's check
(:func:`check_command`) rejects a command that names a missing object, picks with a full
gripper, places what it does not hold or moves an object out of its arm's reach. A command
that passes is executed in physics like the teacher's; the physics then decides success.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import jsonschema
import numpy as np

from gocfdr_des.cosim.planners.context import Proposal, RecoveryContext, adopting
from gocfdr_des.cosim.planners.symbolic import task_jobs
from gocfdr_des.world.control import APPROACH_HEIGHT_M, MoveTo, Pick, Place
from gocfdr_des.world.task.plans import PlanStep, rest_pose
from gocfdr_des.world.task.specs import task_spec
from gocfdr_des.world.twin import REACH_M, TABLE_BODY, arm_base_m, held_objects
from gocfdr_des.world.world import World

__all__ = [
    "ACTIONS",
    "CommandCheck",
    "check_command",
    "command_schema",
    "compact_json",
    "parse_command",
    "proposal_of",
]

ACTIONS = ("pick", "place", "retreat")
"""The symbolic actions of a task-level recovery."""


def compact_json(value: Any) -> str:
    """JSON without spaces after separators (fewer tokens per command)."""
    return json.dumps(value, separators=(",", ":"))


def command_schema(world: World) -> dict[str, Any]:
    """The JSON Schema of a recovery command in ``world``'s scene (names as enums)."""
    layout = world.layout
    bodies = sorted({*layout.objects, *layout.fixtures, TABLE_BODY})
    action = {
        "type": "object",
        "properties": {
            "robot": {"type": "string", "enum": list(layout.robots)},
            "action": {"type": "string", "enum": list(ACTIONS)},
            "object": {"type": "string", "enum": list(layout.objects)},
            "target": {"type": "string", "enum": bodies},
            "position": {
                "type": "array",
                "items": {"type": "number"},
                "minItems": 3,
                "maxItems": 3,
            },
        },
        "required": ["robot", "action"],
        "additionalProperties": False,
    }
    return {
        "type": "object",
        "properties": {
            "plan": {"type": "array", "items": action, "maxItems": 16},
            # the teacher's reason when no recovery exists (the plan is then empty)
            "infeasible": {"type": "string", "maxLength": 200},
        },
        "required": ["plan"],
        "additionalProperties": False,
    }


@dataclass(frozen=True)
class CommandCheck:
    """A model output judged: parses, is schema-valid, passes the twin; why not."""

    parses: bool
    schema_valid: bool
    twin_ok: bool
    reason: str
    actions: tuple[dict[str, Any], ...] = ()

    @property
    def valid(self) -> bool:
        return self.parses and self.schema_valid and self.twin_ok


def _first_json_object(text: str) -> Any:
    """The first JSON value of ``text`` (models may add text after it)."""
    start = text.find("{")
    if start < 0:
        raise ValueError("no JSON object in the output")
    value, _ = json.JSONDecoder().raw_decode(text[start:])
    return value


def check_command(world: World, context: RecoveryContext, text: str) -> CommandCheck:
    """Parse ``text``, validate it against the scene's schema, and check it in the twin:
    every action names an existing robot and object, a pick finds an empty gripper and a
    free object, a place moves the object the robot holds, and both ends of every move lie
    within the arm's reach (``REACH_M`` above the approach height)."""
    try:
        value = _first_json_object(text)
    except ValueError as err:
        return CommandCheck(False, False, False, f"does not parse: {err}")
    try:
        jsonschema.validate(value, command_schema(world))
    except jsonschema.ValidationError as err:
        return CommandCheck(True, False, False, f"schema: {err.message}")
    actions = tuple(value["plan"])
    holder = {obj: robot for robot, obj in held_objects(world).items()}
    jobs = {j.obj: j for j in task_jobs(world, context.task, context.plan)}
    pos = {o: np.asarray(world.body_pos_m(o), dtype=float) for o in world.layout.objects}
    for k, act in enumerate(actions):
        robot, kind, obj = act["robot"], act["action"], act.get("object")
        if kind == "retreat":
            continue
        if obj is None:
            return CommandCheck(True, True, False, f"action {k}: {kind} names no object", actions)
        base = arm_base_m(world, robot)
        if kind == "pick":
            if robot in holder.values():
                return CommandCheck(
                    True, True, False, f"action {k}: {robot} already holds", actions
                )
            if obj in holder:
                return CommandCheck(True, True, False, f"action {k}: {obj} is held", actions)
            dest = pos[obj]
            holder[obj] = robot
        else:
            if holder.get(obj) != robot:
                return CommandCheck(
                    True, True, False, f"action {k}: {robot} places {obj} it does not hold", actions
                )
            if "position" in act:
                dest = np.asarray(act["position"], dtype=float)
            elif obj in jobs and act.get("target", jobs[obj].support) == jobs[obj].support:
                dest = jobs[obj].target_m
            else:
                return CommandCheck(
                    True, True, False, f"action {k}: {obj} has no place target there", actions
                )
            holder.pop(obj)
            pos[obj] = dest
        above = dest + np.array([0.0, 0.0, APPROACH_HEIGHT_M])
        if float(np.linalg.norm(above - base)) > REACH_M:
            return CommandCheck(
                True, True, False, f"action {k}: {obj} out of {robot}'s reach", actions
            )
    return CommandCheck(True, True, True, "", actions)


def resume_index(context: RecoveryContext, handled: frozenset[str] = frozenset()) -> int:
    """Where the nominal plan resumes after a task-level command that moves the objects
    ``handled``: the interrupted retreat (re-run; a no-op at rest); else, for the last job
    begun by then, after its place step when the command handles its object, or from its
    pick when it does not (the command left that job to the plan: it is re-run, so a
    command need not repeat a job the observation cannot show had begun)."""
    plan, index = context.plan, context.interrupted_step
    if plan[index].action == "retreat":
        return index
    objs = {p.obj for p in task_spec(context.task).placements}
    for i in range(index, -1, -1):
        obj = plan[i].obj
        if obj in objs:
            if obj not in handled:
                start = i
                while start > 0 and plan[start - 1].obj == obj:
                    start -= 1
                return start
            for j in range(i, len(plan)):
                if plan[j].action == "place" and plan[j].obj == obj:
                    return j + 1
    return index


def parse_command(world: World, context: RecoveryContext, text: str) -> Proposal:
    """The executable proposal of a model's command (infeasible when the check fails)."""
    return proposal_of(world, context, text, check_command(world, context, text))


def proposal_of(world: World, context: RecoveryContext, text: str, check: CommandCheck) -> Proposal:
    """The executable proposal of ``text`` whose :func:`check_command` result is ``check``
    (infeasible when the check failed); lets a caller that already checked skip a second
    check."""
    if not check.valid or not check.actions:  # an empty plan: the model found no recovery
        return Proposal((), text, context.interrupted_step, (), feasible=False)
    grasps = task_spec(context.task).grasps
    jobs = {j.obj: j for j in task_jobs(world, context.task, context.plan)}
    steps: list[PlanStep] = []
    for act in check.actions:
        robot, kind, obj = act["robot"], act["action"], act.get("object")
        if kind == "retreat":
            rest = rest_pose(world, robot)
            make = adopting(lambda arm, p=rest: MoveTo(arm, target=p))
        elif kind == "pick":
            make = adopting(lambda arm, o=obj, g=grasps[obj]: Pick(arm, obj=o, grasp_spec=g))
        else:
            if "position" in act:
                target, yaw = tuple(float(v) for v in act["position"]), 0.0
            else:
                job = jobs[obj]
                target, yaw = tuple(float(v) for v in job.target_m), job.yaw_rad
            make = adopting(
                lambda arm, o=obj, t=target, y=yaw, g=grasps[obj]: Place(
                    arm, obj=o, target_pos_m=t, target_yaw_rad=y, grasp_spec=g
                )
            )
        steps.append(PlanStep(robot, kind, obj if kind != "retreat" else None, make))
    handled = frozenset(a["object"] for a in check.actions if a.get("object"))
    return Proposal(tuple(steps), text, resume_index(context, handled))
