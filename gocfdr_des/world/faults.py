"""Fault injection (paper Sec. V-A), as :class:`~gocfdr_des.world.runner.EpisodeHook` s.

Each fault is armed at a simulated time ``at_s`` and fires at the first control tick at or
after it where it applies; randomness comes only from the Generator passed in.

- :class:`ObjectDrop` (task level): the grasp releases while a robot carries an object in a
  place motion (weld off, fingers open).
- :class:`PlacementNoise` (task level): the next place motion's target is offset by a planar
  error of random direction and magnitude in ``[min_error_m, max_error_m]``, large enough for
  the object to land off target.
- :class:`ExternalDisturbance` (motion level): the human operator walks up and either puts
  a hand into the robot's path (``obstruct``: at the end point of the segment the robot is
  executing) or takes away the object the robot is about to pick (``remove``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import Literal

import numpy as np

from gocfdr_des.vocabulary import FAULT_LEVEL, FAULT_TYPES, FaultType
from gocfdr_des.world.control import APPROACH_HEIGHT_M, Pick, Place
from gocfdr_des.world.runner import EpisodeHook, PlanRunner
from gocfdr_des.world.scenes import HUMAN_HAND_BODY

__all__ = [
    "FAULT_KINDS",
    "ExternalDisturbance",
    "Fault",
    "FaultEvent",
    "ObjectDrop",
    "PlacementNoise",
    "make_fault",
]

FaultKind = FaultType
FAULT_KINDS: tuple[FaultKind, ...] = FAULT_TYPES

HUMAN_WALK_S = 0.8
"""Time the human takes to walk up and reach (or to carry a removed object away)."""
HUMAN_STANDOFF_Y_M = 0.85
"""The human stands at this y, on the far side of the table (robots are at negative y)."""
HAND_JITTER_M = 0.02
INTERCEPT_FRACTION = (0.95, 1.05)
"""Where along the transport line the intercepting hand stops (uniform fraction range)."""
INTERCEPT_MIN_PATH_M = 0.2
"""Only transports at least this long are intercepted (the hand stops well ahead)."""
"""Half-range of the uniform planar jitter of the hand target of an obstruction."""


@dataclass(frozen=True)
class FaultEvent:
    """A fault that fired: kind, level, time, plan step and a human-readable detail."""

    kind: FaultKind
    level: Literal["task", "motion"]
    time_s: float
    step_index: int
    detail: str


@dataclass
class Fault(EpisodeHook):
    """Base of the faults: armed at ``at_s``; ``event`` is set once it fired."""

    at_s: float
    event: FaultEvent | None = field(default=None, init=False)

    kind: FaultKind = field(default="object_drop", init=False)

    def __post_init__(self) -> None:
        if not (self.at_s >= 0.0 and math.isfinite(self.at_s)):
            raise ValueError(f"Fault time at_s={self.at_s} s must be finite and >= 0")

    def _fire(self, runner: PlanRunner, detail: str) -> None:
        self.event = FaultEvent(
            self.kind, FAULT_LEVEL[self.kind], runner.world.time_s, runner.step_index, detail
        )

    def _armed(self, runner: PlanRunner) -> bool:
        return self.event is None and runner.world.time_s >= self.at_s - 1e-9


@dataclass
class ObjectDrop(Fault):
    """The grasp releases during transport (first place motion at/after ``at_s``)."""

    kind: FaultKind = field(default="object_drop", init=False)

    def on_tick(self, runner: PlanRunner) -> None:
        motion = runner.motion
        if not self._armed(runner) or not isinstance(motion, Place):
            return
        arm = motion.arm
        if arm.held_object is None:
            return
        obj = arm.release()
        arm.set_gripper(closed=False)
        self._fire(runner, f"{arm.name} dropped {obj}")


@dataclass
class PlacementNoise(Fault):
    """Offsets the target of the first place motion starting at/after ``at_s``."""

    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    min_error_m: float = 0.12
    max_error_m: float = 0.18
    kind: FaultKind = field(default="placement_noise", init=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 0.0 <= self.min_error_m <= self.max_error_m:
            raise ValueError(
                f"Placement error range [{self.min_error_m}, {self.max_error_m}] m must satisfy "
                "0 <= min_error_m <= max_error_m"
            )

    def on_tick(self, runner: PlanRunner) -> None:
        motion = runner.motion
        if not self._armed(runner) or not isinstance(motion, Place) or motion.status != "pending":
            return
        radius = self.rng.uniform(self.min_error_m, self.max_error_m)
        angle = self.rng.uniform(-math.pi, math.pi)
        offset = (radius * math.cos(angle), radius * math.sin(angle), 0.0)
        motion.target_offset_m = offset
        self._fire(
            runner, f"place target of {motion.obj} offset by ({offset[0]:+.3f}, {offset[1]:+.3f}) m"
        )


@dataclass
class _Keyframe:
    start_s: float
    end_s: float
    body_from: np.ndarray
    body_to: np.ndarray
    hand_from: np.ndarray
    hand_to: np.ndarray
    on_arrive: Callable[[PlanRunner], None] | None = None


@dataclass
class ExternalDisturbance(Fault):
    """The human obstructs the robot's path or removes the object it is about to pick.

    ``mode="intercept"`` fires when the first pick at/after ``at_s`` has grasped an object
    whose transport (from the object to the point above its place target) is at least
    :data:`INTERCEPT_MIN_PATH_M` long: the hand walks to a point a fraction
    :data:`INTERCEPT_FRACTION` of the way along that line and stays ``dwell_s`` there, so a
    robot that is not stopped in time carries the object into it.
    ``mode="obstruct"`` fires at the first tick at/after ``at_s`` during any motion; the hand
    goes to the end point of the segment the robot is executing (jittered by
    :data:`HAND_JITTER_M`), stays there ``dwell_s`` and then walks back to the pose it started
    from over :data:`HUMAN_WALK_S` (``dwell_s=None``: it stays for good). ``mode="remove"``
    fires at/after ``at_s`` while an object remains to be picked; the hand takes the next
    object to pick and carries it off the table.
    """

    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    mode: Literal["obstruct", "remove", "intercept"] = "obstruct"
    dwell_s: float | None = 3.0
    kind: FaultKind = field(default="external_disturbance", init=False)
    _keys: list[_Keyframe] = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.mode not in ("obstruct", "remove", "intercept"):
            raise ValueError(
                f"Disturbance mode {self.mode!r} must be 'obstruct', 'remove' or 'intercept'"
            )
        if self.dwell_s is not None and not (self.dwell_s >= 0.0 and math.isfinite(self.dwell_s)):
            raise ValueError(f"Dwell time dwell_s={self.dwell_s} s must be finite and >= 0")

    def on_tick(self, runner: PlanRunner) -> None:
        if self._armed(runner) and runner.motion is not None:
            if self.mode == "obstruct":
                self._start_obstruct(runner)
            elif self.mode == "intercept":
                self._start_intercept(runner)
            else:
                self._start_remove(runner)
        self._animate(runner)

    def _start_intercept(self, runner: PlanRunner) -> None:
        motion = runner.motion
        index = runner.step_index
        if not isinstance(motion, Pick) or not motion.grasped:
            return  # the hand steps in once the object is lifted off
        if index + 1 >= len(runner.plan) or runner.plan[index + 1].action != "place":
            return
        place = runner.plan[index + 1].make(motion.arm)  # read its target; nothing runs
        if not isinstance(place, Place):
            return
        start = runner.world.body_pos_m(motion.obj)
        release = place.release_pose().pos_m
        above = np.array([release[0], release[1], release[2] + APPROACH_HEIGHT_M])
        if float(np.linalg.norm(above - start)) < INTERCEPT_MIN_PATH_M:
            return  # too short a transport to step into: wait for the next one
        fraction = self.rng.uniform(*INTERCEPT_FRACTION)
        goal = start + fraction * (above - start)
        goal[:2] += self.rng.uniform(-HAND_JITTER_M, HAND_JITTER_M, size=2)
        self._walk_and_dwell(runner, goal)
        self._fire(
            runner, f"human hand steps into the transport path of {motion.robot} at {goal.round(3)}"
        )

    def _walk_and_dwell(self, runner: PlanRunner, goal: np.ndarray) -> None:
        on_arrive: Callable[[PlanRunner], None] | None = None
        if self.dwell_s is not None:
            home_body, home_hand = runner.world.human_pose_m()
            on_arrive = partial(
                self._dwell_then_return,
                dwell_s=self.dwell_s,
                home_body_m=home_body,
                home_hand_m=home_hand,
            )
        self._walk_to(runner, goal, on_arrive=on_arrive)

    def _start_obstruct(self, runner: PlanRunner) -> None:
        assert runner.motion is not None  # checked by the caller
        goal = runner.motion.current_goal_m().copy()
        goal[:2] += self.rng.uniform(-HAND_JITTER_M, HAND_JITTER_M, size=2)
        self._walk_and_dwell(runner, goal)
        self._fire(
            runner, f"human hand moves into the path of {runner.motion.robot} at {goal.round(3)}"
        )

    def _dwell_then_return(
        self, runner: PlanRunner, dwell_s: float, home_body_m: np.ndarray, home_hand_m: np.ndarray
    ) -> None:
        """Hold the arrival pose for ``dwell_s``, then walk back to the home pose."""
        body, hand = runner.world.human_pose_m()
        leave_s = runner.world.time_s + dwell_s
        if dwell_s > 0.0:
            self._keys.append(_Keyframe(runner.world.time_s, leave_s, body, body, hand, hand))
        self._keys.append(
            _Keyframe(leave_s, leave_s + HUMAN_WALK_S, body, home_body_m, hand, home_hand_m)
        )

    def _start_remove(self, runner: PlanRunner) -> None:
        later = runner.plan[runner.step_index :]
        target = next((s.obj for s in later if s.action == "pick" and s.obj), None)
        if target is None:
            return
        motion = runner.motion
        if isinstance(motion, Pick) and motion.obj == target and motion.grasped:
            return  # already in the gripper
        obj_pos = runner.world.body_pos_m(target)
        world = runner.world

        def grab(r: PlanRunner) -> None:
            world.attach(world.body_id(HUMAN_HAND_BODY), world.weld_id("human", target))
            body, hand = world.human_pose_m()
            away_hand = np.array([body[0], body[1] + 0.25, 1.0])
            now = r.world.time_s
            self._keys.append(_Keyframe(now, now + HUMAN_WALK_S, body, body, hand, away_hand))

        self._walk_to(runner, obj_pos, on_arrive=grab)
        self._fire(runner, f"human removes {target}")

    def _walk_to(
        self,
        runner: PlanRunner,
        hand_goal_m: np.ndarray,
        on_arrive: Callable[[PlanRunner], None] | None = None,
    ) -> None:
        body, hand = runner.world.human_pose_m()
        body_goal = np.array([hand_goal_m[0], HUMAN_STANDOFF_Y_M, body[2]])
        now = runner.world.time_s
        self._keys.append(
            _Keyframe(now, now + HUMAN_WALK_S, body, body_goal, hand, hand_goal_m, on_arrive)
        )

    def _animate(self, runner: PlanRunner) -> None:
        if not self._keys:
            return
        key = self._keys[0]
        now = runner.world.time_s
        s = min(1.0, max(0.0, (now - key.start_s) / (key.end_s - key.start_s)))
        runner.world.set_human_pose(
            key.body_from + s * (key.body_to - key.body_from),
            key.hand_from + s * (key.hand_to - key.hand_from),
        )
        if s >= 1.0:
            self._keys.pop(0)
            if key.on_arrive is not None:
                key.on_arrive(runner)


def make_fault(kind: str, at_s: float, rng: np.random.Generator, **options: object) -> Fault:
    """Construct a fault by name (one of :data:`FAULT_KINDS`).

    ``options`` go to the fault's constructor (e.g. ``mode="remove"``).
    """
    if kind == "object_drop":
        return ObjectDrop(at_s, **options)  # type: ignore[arg-type]
    if kind == "placement_noise":
        return PlacementNoise(at_s, rng=rng, **options)  # type: ignore[arg-type]
    if kind == "external_disturbance":
        return ExternalDisturbance(at_s, rng=rng, **options)  # type: ignore[arg-type]
    raise ValueError(f"Unknown fault kind {kind!r}; expected one of {', '.join(FAULT_KINDS)}")
