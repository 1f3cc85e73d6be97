"""High-level arm motions (move to, pick, place) as state machines ticked once per control period.

Usage per control period: call ``motion.tick()`` for every active motion (it writes the arm's
servo commands for the coming period and returns whether the motion is finished), then
``world.step_control()``. :func:`run_motion` does this for one motion. A motion can be
:meth:`Motion.stop`-ped at any tick: the arm then holds its current position and the motion
reports ``status == "stopped"``. ``elapsed_s`` is the simulated time the motion has run.

Grasp simplification: the 2F-85 fingers really close around the object (their contacts are
simulated), but the object is then held by a weld equality constraint between the gripper
base and the object, activated only when both finger pads touch the object after closing
(or, for thin objects, when the object lies within :data:`CAPTURE_RADIUS_M` of the TCP).
Friction grasping is not relied upon. Releasing deactivates the weld and opens the fingers.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from gocfdr_des.world.ik import DifferentialIK, ToolPose
from gocfdr_des.world.robot import GRIPPER_CLOSED_CTRL, GRIPPER_OPEN_CTRL, RobotHandles
from gocfdr_des.world.world import World

__all__ = [
    "CAPTURE_RADIUS_M",
    "Arm",
    "GraspSpec",
    "Motion",
    "MotionStatus",
    "MoveTo",
    "Pick",
    "Place",
    "run_motion",
    "yaw_of_quat",
]

MotionStatus = Literal["pending", "running", "done", "stopped"]

TCP_SPEED_M_S = 0.35
"""Cruise speed of the tool centre point along a straight segment."""
YAW_SPEED_RAD_S = 1.5
"""Cruise speed of the tool yaw."""
MIN_SEGMENT_S = 0.25
"""Shortest duration of a Cartesian segment."""
SETTLE_TOL_M = 0.004
"""A segment ends once the measured TCP is this close to the segment's end pose..."""
SETTLE_TIMEOUT_S = 0.4
"""... or this long after its nominal end."""
GRIPPER_CLOSE_S = 0.6
"""Time given to the fingers to close."""
GRIPPER_OPEN_S = 0.35
"""Time given to the fingers to open."""
APPROACH_HEIGHT_M = 0.12
"""Vertical approach / retreat distance of pick and place."""
LIFT_HEIGHT_M = 0.18
"""Height the object is lifted to after a grasp."""
RELEASE_CLEARANCE_M = 0.008
"""Height above the place target at which the object is released."""
CAPTURE_RADIUS_M = 0.02
"""Grasp capture: object origin within this distance of the grasp point suffices."""


def yaw_of_quat(quat: np.ndarray) -> float:
    """Rotation about world z of a (w, x, y, z) quaternion (heading of its x axis)."""
    w, x, y, z = (float(v) for v in quat)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


@dataclass(frozen=True)
class GraspSpec:
    """Where to grasp an object, in the object's frame projected on the horizontal plane.

    Attributes:
        tcp_offset_z_m: TCP height above the object origin at the grasp.
        yaw_offset_rad: Tool yaw relative to the object's yaw (0: fingers close along the
            object's local y axis).
    """

    tcp_offset_z_m: float = 0.0
    yaw_offset_rad: float = 0.0


class Arm:
    """Command interface of one robot: IK, gripper and grasp state.

    Args:
        world: The world the robot lives in.
        robot: Robot name.
    """

    def __init__(self, world: World, robot: str) -> None:
        if robot not in world.robots:
            raise ValueError(
                f"Scene {world.layout.name!r} has no robot {robot!r}; "
                f"robots: {', '.join(world.robots)}"
            )
        self.world = world
        self.name = robot
        self.handles: RobotHandles = world.robots[robot]
        self.ik = DifferentialIK(world.model, self.handles, self.measured_q_rad())
        self.held_object: str | None = None
        self._weld: int | None = None

    def measured_q_rad(self) -> np.ndarray:
        """Measured arm joint positions."""
        return self.world.data.qpos[self.handles.qpos_adr].copy()

    def tcp_pos_m(self) -> np.ndarray:
        """Measured TCP (pinch site) position."""
        return self.world.data.site_xpos[self.handles.tcp_site].copy()

    def command(self) -> None:
        """Write ``ik.q_cmd`` to the arm's position servos."""
        self.world.data.ctrl[self.handles.arm_actuators] = self.ik.q_cmd

    def hold(self) -> None:
        """Hold the last commanded joint position (at most one control period ahead of the
        measured one, so the arm stops where it is, with the servos' usual gravity sag)."""
        self.command()

    def set_gripper(self, closed: bool) -> None:
        """Command the fingers fully closed or open."""
        ctrl = GRIPPER_CLOSED_CTRL if closed else GRIPPER_OPEN_CTRL
        self.world.data.ctrl[self.handles.gripper_actuator] = ctrl

    def pads_touch(self, obj: str) -> bool:
        """Whether both finger pads are in contact with ``obj``."""
        body = self.world.body_id(obj)
        data, model = self.world.data, self.world.model
        left = right = False
        for i in range(data.ncon):
            g1, g2 = int(data.contact.geom1[i]), int(data.contact.geom2[i])
            for pad, other in ((g1, g2), (g2, g1)):
                if model.geom_bodyid[other] != body:
                    continue
                left |= pad in self.handles.left_pad_geoms
                right |= pad in self.handles.right_pad_geoms
        return left and right

    def grasp(self, obj: str) -> None:
        """Activate the weld holding ``obj`` at its current pose relative to the hand."""
        weld = self.world.weld_id(self.name, obj)
        self.world.attach(self.handles.hand_body, weld)
        self.held_object, self._weld = obj, weld

    def release(self) -> str | None:
        """Deactivate the grasp weld (if any); returns the released object."""
        obj = self.held_object
        if self._weld is not None:
            self.world.detach(self._weld)
        self.held_object, self._weld = None, None
        return obj


# ---------------------------------------------------------------------------- segments
class _Segment(ABC):
    """One phase of a motion; ``tick`` returns True when the phase is over."""

    @abstractmethod
    def tick(self, arm: Arm, dt_s: float) -> bool: ...


@dataclass
class _Line(_Segment):
    """Straight TCP line with minimum-jerk timing to a pose given by ``goal()``."""

    goal: Callable[[], ToolPose]
    _start: ToolPose | None = None
    _end: ToolPose | None = None
    _duration_s: float = 0.0
    _t_s: float = 0.0

    def tick(self, arm: Arm, dt_s: float) -> bool:
        if self._end is None:
            pos, rot = arm.ik.commanded_pose()
            start_yaw = math.atan2(rot[1, 0], rot[0, 0])
            self._end = self.goal()
            end_yaw = start_yaw + _wrap(self._end.yaw_rad - start_yaw)
            self._end = ToolPose(self._end.pos_m, end_yaw)
            self._start = ToolPose.at(pos, start_yaw)
            dist = float(np.linalg.norm(np.subtract(self._end.pos_m, pos)))
            self._duration_s = max(
                MIN_SEGMENT_S, dist / TCP_SPEED_M_S, abs(end_yaw - start_yaw) / YAW_SPEED_RAD_S
            )
        self._t_s += dt_s
        s = _min_jerk(min(1.0, self._t_s / self._duration_s))
        assert self._start is not None  # set above on the first tick
        # start + s (end - start) per coordinate, in plain floats (the same IEEE operations
        # as the numpy expression, without its per-tick arrays)
        (x0, y0, z0), (x1, y1, z1) = self._start.pos_m, self._end.pos_m
        pos = (x0 + s * (x1 - x0), y0 + s * (y1 - y0), z0 + s * (z1 - z0))
        yaw = self._start.yaw_rad + s * (self._end.yaw_rad - self._start.yaw_rad)
        arm.ik.step(ToolPose(pos, yaw), dt_s)
        arm.command()
        if self._t_s < self._duration_s:
            return False
        err = float(np.linalg.norm(arm.tcp_pos_m() - np.asarray(self._end.pos_m)))
        return err < SETTLE_TOL_M or self._t_s >= self._duration_s + SETTLE_TIMEOUT_S


@dataclass
class _Wait(_Segment):
    duration_s: float
    on_start: Callable[[Arm], None] | None = None
    _t_s: float = 0.0
    _started: bool = False

    def tick(self, arm: Arm, dt_s: float) -> bool:
        if not self._started:
            self._started = True
            if self.on_start is not None:
                self.on_start(arm)
        self._t_s += dt_s
        arm.command()
        return self._t_s >= self.duration_s - 1e-9


def _min_jerk(s: float) -> float:
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def _wrap(angle_rad: float) -> float:
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


# ----------------------------------------------------------------------------- motions
@dataclass
class Motion(ABC):
    """Base of the high-level motions: a sequence of segments advanced by :meth:`tick`."""

    arm: Arm
    status: MotionStatus = field(default="pending", init=False)
    elapsed_s: float = field(default=0.0, init=False)
    _segments: Iterator[_Segment] | None = field(default=None, init=False, repr=False)
    _current: _Segment | None = field(default=None, init=False, repr=False)

    @property
    def robot(self) -> str:
        """Name of the robot executing the motion."""
        return self.arm.name

    @property
    def label(self) -> str:
        """Short text such as ``pick(red workpiece)``."""
        return type(self).__name__.lower()

    @abstractmethod
    def _plan(self) -> Iterator[_Segment]:
        """Yield the segments; runs lazily, so later segments see the state at their start."""

    @property
    def finished(self) -> bool:
        """True once done or stopped."""
        return self.status in ("done", "stopped")

    def tick(self) -> bool:
        """Advance one control period (write commands for it); returns True when finished."""
        if self.finished:
            return True
        if self._segments is None:
            self._segments = self._plan()
            self.status = "running"
        dt_s = self.arm.world.control_period_s
        self.elapsed_s += dt_s
        if self._current is None:
            self._current = next(self._segments, None)
            if self._current is None:
                self.status = "done"
                return True
        if self._current.tick(self.arm, dt_s):
            # Finish in the tick the last segment ends, not one tick later.
            self._current = next(self._segments, None)
            if self._current is None:
                self.status = "done"
                return True
        return False

    def current_goal_m(self) -> np.ndarray:
        """End position of the segment being executed (the measured TCP if none)."""
        goal = getattr(self._current, "_end", None)
        return np.asarray(goal.pos_m) if goal is not None else self.arm.tcp_pos_m()

    def stop(self) -> None:
        """Stop now: the arm holds its current position (see :meth:`Arm.hold`); grasps are
        kept."""
        if self.finished:
            return
        self.arm.hold()
        self.status = "stopped"


@dataclass
class MoveTo(Motion):
    """Move the TCP along a straight line to ``target``."""

    target: ToolPose = field(default_factory=lambda: ToolPose((0.0, 0.0, 1.0)))

    def _plan(self) -> Iterator[_Segment]:
        yield _Line(lambda: self.target)


@dataclass
class Pick(Motion):
    """Approach ``obj`` from above, close the fingers, grasp (weld) if held, lift.

    The grasp pose comes from the object's pose when the motion starts, or, when
    ``object_pose`` is given, from that believed pose (position of the object's origin,
    yaw) instead: a planner that only estimates the object's pose grasps where it believes
    the object is. ``grasped`` tells afterwards whether the weld was activated.
    """

    obj: str = ""
    grasp_spec: GraspSpec = field(default_factory=GraspSpec)
    object_pose: tuple[tuple[float, float, float], float] | None = None
    grasped: bool = field(default=False, init=False)

    @property
    def label(self) -> str:
        return f"pick({self.obj})"

    def grasp_pose(self) -> ToolPose:
        """TCP pose of the grasp from the object's current pose."""
        world = self.arm.world
        if self.object_pose is None:
            pos, obj_yaw = world.body_pos_m(self.obj), yaw_of_quat(world.body_quat(self.obj))
        else:
            pos, obj_yaw = np.asarray(self.object_pose[0], dtype=float), self.object_pose[1]
        yaw = obj_yaw + self.grasp_spec.yaw_offset_rad
        yaw = _wrap(yaw)
        if abs(yaw) > math.pi / 2:  # the gripper is symmetric: keep the wrist near home
            yaw = _wrap(yaw + math.pi)
        return ToolPose.at(pos + np.array([0.0, 0.0, self.grasp_spec.tcp_offset_z_m]), yaw)

    def _plan(self) -> Iterator[_Segment]:
        self.arm.world.body_id(self.obj)  # fail early on an unknown object
        grasp = self.grasp_pose()
        yield _Wait(0.0, on_start=lambda arm: arm.set_gripper(closed=False))
        yield _Line(lambda: grasp.offset(dz_m=APPROACH_HEIGHT_M))
        yield _Line(lambda: grasp)
        yield _Wait(GRIPPER_CLOSE_S, on_start=lambda arm: arm.set_gripper(closed=True))
        yield _Wait(0.0, on_start=self._try_grasp)
        yield _Line(lambda: grasp.offset(dz_m=LIFT_HEIGHT_M))

    def _try_grasp(self, arm: Arm) -> None:
        near = np.linalg.norm(
            arm.world.body_pos_m(self.obj)
            - (arm.tcp_pos_m() - np.array([0.0, 0.0, self.grasp_spec.tcp_offset_z_m]))
        )
        if arm.pads_touch(self.obj) or near < CAPTURE_RADIUS_M:
            arm.grasp(self.obj)
            self.grasped = True


@dataclass
class Place(Motion):
    """Carry the held object above ``target_pos_m`` (object origin), lower, release, retreat.

    ``target_pos_m`` is where the object's origin should come to rest; the object is released
    :data:`RELEASE_CLEARANCE_M` above it. ``target_yaw_rad`` is the object's final yaw.
    ``target_offset_m`` is added to the target (used to inject placement noise).
    ``released`` tells whether the motion released the object itself (at its release pose),
    as opposed to a grasp lost on the way (an injected drop releases the weld directly).
    """

    obj: str = ""
    target_pos_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    target_yaw_rad: float = 0.0
    grasp_spec: GraspSpec = field(default_factory=GraspSpec)
    target_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    released: bool = field(default=False, init=False)  # the motion opened the gripper itself

    @property
    def label(self) -> str:
        return f"place({self.obj})"

    def release_pose(self) -> ToolPose:
        """TCP pose at which the object is released."""
        target = np.add(self.target_pos_m, self.target_offset_m)
        z = target[2] + self.grasp_spec.tcp_offset_z_m + RELEASE_CLEARANCE_M
        yaw = _wrap(self.target_yaw_rad + self.grasp_spec.yaw_offset_rad)
        if abs(yaw) > math.pi / 2:
            yaw = _wrap(yaw + math.pi)
        return ToolPose.at((target[0], target[1], z), yaw)

    def _held_correction_m(self) -> np.ndarray:
        """Commanded-TCP shift that puts the *measured* held object on the target.

        While ``obj`` is held, the object's offset from the commanded TCP (grasp offset plus
        steady servo sag) is measured and compensated; otherwise the nominal grasp offset
        is used.
        """
        if self.arm.held_object != self.obj:
            return np.zeros(3)
        cmd_tcp, _ = self.arm.ik.commanded_pose()
        obj = self.arm.world.body_pos_m(self.obj)
        nominal = np.array([0.0, 0.0, -self.grasp_spec.tcp_offset_z_m])
        return nominal - (obj - cmd_tcp)

    def _corrected(self, pose: ToolPose) -> ToolPose:
        dx, dy, dz = self._held_correction_m()
        return pose.offset(dx, dy, dz)

    def _plan(self) -> Iterator[_Segment]:
        self.arm.world.body_id(self.obj)
        release = self.release_pose()
        lifted = max(release.pos_m[2] + APPROACH_HEIGHT_M, self.arm.tcp_pos_m()[2])
        above = ToolPose((*release.pos_m[:2], lifted), release.yaw_rad)
        yield _Line(lambda: self._corrected(above))
        yield _Line(lambda: self._corrected(release))
        yield _Wait(GRIPPER_OPEN_S, on_start=self._let_go)
        yield _Line(lambda: release.offset(dz_m=APPROACH_HEIGHT_M))

    def _let_go(self, arm: Arm) -> None:
        self.released = True
        arm.release()
        arm.set_gripper(closed=False)


def run_motion(world: World, motion: Motion, max_duration_s: float = 30.0) -> float:
    """Tick ``motion`` and step ``world`` until it finishes; returns its duration (s).

    Raises:
        TimeoutError: the motion did not finish within ``max_duration_s`` simulated seconds.
    """
    while not motion.tick():
        world.step_control()
        if motion.elapsed_s > max_duration_s:
            raise TimeoutError(
                f"Motion {motion.label} of robot {motion.robot!r} did not finish within "
                f"{max_duration_s} s"
            )
    return motion.elapsed_s
