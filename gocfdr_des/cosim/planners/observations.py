"""Each framework's observation, and the scene estimate a planner can rebuild from it alone.

Paper Sec. III-B and V-B: the spatial-constraint baseline (ReKep-style) abstracts every
object as one keypoint, and "the keypoint-based spatial observations often lack sufficient
geometric detail" for the replanner's global spatial reasoning; the textual baseline's
replanner gets text (the task, the constraints and the violated one) while the image goes
to the VLM checker only; GoC uplinks its 3D-SG and edge-point contours (Sec. IV-A/B). Under
``cosim.recovery_information: representation`` the task-level planner of each framework (its
LLM's stand-in, the same symbolic logic,
:func:`~gocfdr_des.cosim.planners.symbolic.plan_on_estimate`) plans on what its
representation carries:

- **goc** keeps the relations (3D-SG), positions and extents (contours): the physics state,
  :func:`~gocfdr_des.cosim.planners.estimate.full_state_estimate`; it loses nothing the
  planner uses.
- **spatial_constraint** keeps one point per object (its box centre, to the millimetre the
  prompt writes); it loses the extents (a cube of :data:`DEFAULT_HALF_EXTENT_M` stands in),
  the yaw (:data:`DEFAULT_YAW_RAD`) and the tilt; a placement holds when its keypoint is
  near its target (:data:`KEYPOINT_PLACE_TOL_M`, :data:`KEYPOINT_HEIGHT_TOL_M`).
- **textual_constraint** keeps what a vision-language description of the frame carries
  (:mod:`.description`, made by :mod:`gocfdr_des.cosim.frame_description`): the object
  names, horizontal positions rounded to ``cosim.text_description.position_resolution``
  (10 cm unless set) and the support and grasp relations; it loses the heights (inferred
  from the support), the extents and the yaw.

The grasp state (which gripper holds what), the arms, the fixtures, the table and the
nominal plan are known to every framework (:mod:`.estimate`). A pick planned on an estimate
grasps where the estimate puts the object (``Pick.object_pose``); physics then decides
whether the fingers close on it, how it sits in the hand and where it lands.
"""

from __future__ import annotations

import re

import numpy as np

from gocfdr_des.cosim.planners.context import RecoveryContext, tcp_pose
from gocfdr_des.cosim.planners.description import ObjectDescription, parse_description
from gocfdr_des.cosim.planners.estimate import (
    LOST_EXTENT,
    LOST_POSITION,
    LOST_RELATIONS,
    LOST_YAW,
    ObjectEstimate,
    SceneEstimate,
    full_state_estimate,
    grasp_state,
)
from gocfdr_des.cosim.planners.footprints import box_at
from gocfdr_des.cosim.planners.symbolic import task_jobs
from gocfdr_des.frameworks import prompts
from gocfdr_des.frameworks.recovery_prompts import world_task_config
from gocfdr_des.scenario.fdr_schema import TaskConfig
from gocfdr_des.vocabulary import framework_named
from gocfdr_des.world.triplets import caption_of
from gocfdr_des.world.twin import body_box_m, table_top_z_m
from gocfdr_des.world.world import World

__all__ = [
    "DEFAULT_HALF_EXTENT_M",
    "DEFAULT_YAW_RAD",
    "KEYPOINT_HEIGHT_TOL_M",
    "KEYPOINT_PLACE_TOL_M",
    "framework_estimate",
    "keypoint_estimate",
    "parse_keypoints",
    "text_estimate",
]

DEFAULT_HALF_EXTENT_M = 0.03
"""Half-size of the box assumed for an object whose extent the observation lacks (a 6 cm
cube: the order of the tasks' items, 5-18 cm)."""
DEFAULT_YAW_RAD = 0.0
"""Yaw assumed for an object whose orientation the observation lacks (the layout's)."""
KEYPOINT_PLACE_TOL_M = 0.04
"""Keypoint constraint of a placement: the object's keypoint within this (horizontally) of
its nominal target..."""
KEYPOINT_HEIGHT_TOL_M = 0.02
"""... and within this vertically."""

_LOST_ALL = (LOST_POSITION, LOST_EXTENT, LOST_YAW, LOST_RELATIONS)
"""What an object the description does not place lacks: everything."""

_KEYPOINT = re.compile(r"^k\d+ (?P<caption>.+): \[(?P<x>[^,]+), (?P<y>[^,]+), (?P<z>[^\]]+)\]$")


def parse_keypoints(text: str) -> dict[str, np.ndarray]:
    """Caption -> keypoint of :func:`~gocfdr_des.frameworks.prompts.keypoints_text`."""
    points = {}
    for line in text.splitlines():
        match = _KEYPOINT.match(line.strip())
        if match is None:
            raise ValueError(f"Not a keypoint line: {line!r}")
        points[match["caption"]] = np.array([float(match[k]) for k in "xyz"])
    return points


def _default_box(pos_m: np.ndarray, yaw_rad: float) -> tuple[np.ndarray, np.ndarray, tuple]:
    centre_b, half_b = np.zeros(3), np.full(3, DEFAULT_HALF_EXTENT_M)
    return centre_b, half_b, box_at(centre_b, half_b, pos_m, yaw_rad)


def _estimated(pos_m: np.ndarray, yaw_rad: float, lost: tuple[str, ...]) -> ObjectEstimate:
    centre_b, half_b, box = _default_box(pos_m, yaw_rad)
    return ObjectEstimate(np.asarray(pos_m, dtype=float), yaw_rad, centre_b, half_b, box, lost)


def keypoint_estimate(world: World, context: RecoveryContext, task: TaskConfig) -> SceneEstimate:
    """The spatial-constraint baseline's scene: the keypoints of its prompt only.

    Each object is its keypoint (its box centre, to the millimetre the prompt writes) with a
    default cube (:data:`DEFAULT_HALF_EXTENT_M`) and the default yaw; a placement holds when
    the keypoint lies within :data:`KEYPOINT_PLACE_TOL_M` / :data:`KEYPOINT_HEIGHT_TOL_M` of
    its nominal target (a keypoint-distance constraint: tilt and overhang are invisible).
    """
    points = parse_keypoints(prompts.keypoints_text(world_task_config(world, task)))
    layout = world.layout
    objects = {
        obj: _estimated(points[caption_of(obj, layout)], DEFAULT_YAW_RAD, (LOST_EXTENT, LOST_YAW))
        for obj in layout.objects
    }
    why_not: dict[str, str | None] = {}
    for job in task_jobs(world, context.task, context.plan):
        offset = objects[job.obj].pos_m - job.target_m
        horizontal, vertical = float(np.linalg.norm(offset[:2])), abs(float(offset[2]))
        problem = None
        if horizontal > KEYPOINT_PLACE_TOL_M or vertical > KEYPOINT_HEIGHT_TOL_M:
            problem = (
                f"keypoint of {job.obj} is {horizontal:.3f} m (horizontal), {vertical:.3f} m "
                f"(vertical) from its target"
            )
        why_not[job.obj] = problem
    holder, human_held = grasp_state(world)
    return SceneEstimate("keypoints", objects, holder, human_held, why_not)


def text_estimate(world: World, context: RecoveryContext, description: str) -> SceneEstimate:
    """The textual baseline's scene: what its description says (:mod:`.description`).

    Each visible object is at its described (rounded) horizontal position; its height is
    inferred from its described support: at the placement's nominal height when it is
    where its placement puts it, else half a default cube above what it stands on or sits
    in (the table's or a fixture's top or floor, a described object's estimate). A
    placement holds when the description states its relation. An object the description
    does not place is where the program last put it: at its target once its place step
    has run, else at its nominal spot. Extents and yaw are never described.
    """
    layout = world.layout
    described = parse_description(description)
    by_obj = {o: described.get(caption_of(o, layout)) for o in layout.objects}
    holder, human_held = grasp_state(world)
    heights = _SupportHeights(world, by_obj)
    objects: dict[str, ObjectEstimate] = {}
    why_not: dict[str, str | None] = {}
    lost = (LOST_EXTENT, LOST_YAW)
    for job in task_jobs(world, context.task, context.plan):
        obj, text = job.obj, by_obj[job.obj]
        relation, support = job.placement.relation, caption_of(job.support, layout)
        placed = text is not None and text.related(relation, support)
        if obj in holder:
            pos = tcp_pose(world, holder[obj]).pos_m - np.array([0, 0, job.grasp.tcp_offset_z_m])
            objects[obj], why_not[obj] = _estimated(pos, job.yaw_rad, lost), "held"
            continue
        if text is None or text.xy_m is None:
            done = job.place_step <= context.interrupted_step
            pos = job.target_m if done else _nominal_position(world, obj)
            objects[obj] = _estimated(pos, job.yaw_rad if done else DEFAULT_YAW_RAD, _LOST_ALL)
            why_not[obj] = f"{obj} is not visible in the description"
            continue
        z = float(job.target_m[2]) if placed else heights.of(obj)
        pos = np.array([*text.xy_m, z])
        objects[obj] = _estimated(pos, job.yaw_rad if placed else DEFAULT_YAW_RAD, lost)
        why_not[obj] = None if placed else f"described: {text.caption} not {relation} {support}"
    for obj in layout.objects:  # items no placement names
        if obj not in objects:
            text = by_obj[obj]
            if text is None or text.xy_m is None:
                pos = _nominal_position(world, obj)
            else:
                pos = np.array([*text.xy_m, heights.of(obj)])
            objects[obj] = _estimated(pos, DEFAULT_YAW_RAD, lost)
    return SceneEstimate("text", objects, holder, human_held, why_not)


class _SupportHeights:
    """The height of an object's origin inferred from its described support: half a
    default cube above the supporting surface (a fixture's or the table's top, or its floor
    for ``inside``; a described object's inferred top), the table's when none is stated."""

    def __init__(self, world: World, by_obj: dict[str, ObjectDescription | None]) -> None:
        layout = world.layout
        self.by_caption = {caption_of(o, layout): o for o in layout.objects}
        self.fixtures = {caption_of(f, layout): body_box_m(world, f) for f in layout.fixtures}
        self.table_z_m = table_top_z_m(world)
        self.by_obj = by_obj
        self._memo: dict[str, float] = {}

    def of(self, obj: str, depth: int = 0) -> float:
        if obj in self._memo:
            return self._memo[obj]
        floor = self.table_z_m
        text = self.by_obj.get(obj)
        for relation, other in () if text is None else text.relations:
            if other in self.fixtures:
                lo, hi = self.fixtures[other]
                floor = float(lo[2] if relation == "inside" else hi[2])
                break
            if other in self.by_caption and depth < len(self.by_obj):
                floor = self.of(self.by_caption[other], depth + 1) + DEFAULT_HALF_EXTENT_M
                break
        self._memo[obj] = floor + DEFAULT_HALF_EXTENT_M
        return self._memo[obj]


def _nominal_position(world: World, obj: str) -> np.ndarray:
    """The object's position in the scene's nominal layout (the model's initial pose)."""
    adr = world.free_joint_qpos_adr(obj)
    return np.array(world.model.qpos0[adr : adr + 3], dtype=float)


def framework_estimate(
    framework: str,
    world: World,
    context: RecoveryContext,
    task: TaskConfig,
    description: str | None = None,
) -> SceneEstimate:
    """The scene ``framework``'s task-level planner sees under ``representation``: rebuilt
    from what its recovery observation carries (the facts' ``recovery_observation``;
    ``description``: the text of a textual framework, :mod:`.description`)."""
    observation = framework_named(framework).recovery_observation
    if observation == "scene_graph":
        return full_state_estimate(world, context.task)
    if observation == "keypoints":
        return keypoint_estimate(world, context, task)
    if description is None:
        raise ValueError(f"{framework!r} plans on a scene description; none was given")
    return text_estimate(world, context, description)
