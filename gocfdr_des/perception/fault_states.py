"""The fault states a perception dataset shows, and the one perturbation the co-simulation
has no fault for: a knocked-over object.

Frame labels (``fault`` of a frame's JSON): ``none``; ``dropped`` (an
:class:`~gocfdr_des.world.faults.ObjectDrop` released the grasp); ``misplaced`` (the place
motion offset by :class:`~gocfdr_des.world.faults.PlacementNoise` has released the object);
``knocked_over`` (:class:`KnockOver` tipped an object onto its side); ``human_near`` (an
:class:`~gocfdr_des.world.faults.ExternalDisturbance` human is away from its home pose: from
the moment it starts walking up, through the hand's dwell at the table, until it is back).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import mujoco
import numpy as np

from gocfdr_des.world.control import Pick, Place
from gocfdr_des.world.faults import HUMAN_WALK_S, Fault, make_fault
from gocfdr_des.world.geometry import body_aabb_m, body_collision_geoms
from gocfdr_des.world.runner import EpisodeHook, PlanRunner

__all__ = [
    "FRAME_FAULTS",
    "KNOCK_CLEARANCE_M",
    "KNOCK_PUSH_M",
    "FaultState",
    "FrameFault",
    "KnockOver",
]

FrameFault = Literal["none", "dropped", "misplaced", "knocked_over", "human_near"]
FRAME_FAULTS: tuple[FrameFault, ...] = (
    "none",
    "dropped",
    "misplaced",
    "knocked_over",
    "human_near",
)
KNOCK_PUSH_M = (0.06, 0.14)
"""Range of the planar push (uniform) of a knocked-over object, in a uniform direction:
enough to leave a container's 13 cm floor or a stack's top."""
KNOCK_TRIES = 12
"""Draws of (axis, push) tried until the tipped object overlaps nothing; then no push."""
KNOCK_MAX_PENETRATION_M = 0.002
KNOCK_CLEARANCE_M = 0.002
"""The tipped object is set this far above the surface it rested on, then falls onto it."""


@dataclass
class KnockOver(EpisodeHook):
    """At the first tick at/after ``at_s``, tip one object not held or being handled by 90
    degrees about a horizontal axis of uniform azimuth and push it by :data:`KNOCK_PUSH_M` in
    a uniform direction; a draw that leaves it overlapping another body by more than
    :data:`KNOCK_MAX_PENETRATION_M` is redrawn (:data:`KNOCK_TRIES` times, then no push).

    An object already placed by the plan is preferred (a knocked-over stack or item in a
    container); otherwise any free object. ``time_s`` and ``obj`` are set once it happened.
    """

    at_s: float
    rng: np.random.Generator
    time_s: float | None = field(default=None, init=False)
    obj: str | None = field(default=None, init=False)

    def on_tick(self, runner: PlanRunner) -> None:
        world = runner.world
        if self.time_s is not None or world.time_s < self.at_s - 1e-9:
            return
        held = {arm.held_object for arm in runner.arms.values()}
        motion = runner.motion
        busy = motion.obj if isinstance(motion, Pick | Place) and not motion.finished else None
        free = [o for o in world.layout.objects if o not in held and o != busy]
        if not free:
            return
        placed = {
            runner.plan[r.index].obj
            for r in runner.records
            if r.index < len(runner.plan)
            and runner.plan[r.index].action == "place"
            and r.status == "done"
        }
        pool = [o for o in free if o in placed] or free
        obj = pool[int(self.rng.integers(len(pool)))]
        geoms = body_collision_geoms(world.model, [world.body_id(obj)])
        bottom_before = body_aabb_m(world.model, world.data, geoms)[0][2]
        start_pos, start_quat = world.body_pos_m(obj), world.body_quat(obj)
        for attempt in range(KNOCK_TRIES + 1):
            azimuth = self.rng.uniform(-math.pi, math.pi)
            push = self.rng.uniform(*KNOCK_PUSH_M) if attempt < KNOCK_TRIES else 0.0
            direction = self.rng.uniform(-math.pi, math.pi)
            dq = np.empty(4)
            axis = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
            mujoco.mju_axisAngle2Quat(dq, axis, math.pi / 2)
            quat = np.empty(4)
            mujoco.mju_mulQuat(quat, dq, start_quat)
            pos = start_pos.copy()
            pos[:2] += push * np.array([math.cos(direction), math.sin(direction)])
            world.set_object_pose(obj, pos, quat)
            bottom_after = body_aabb_m(world.model, world.data, geoms)[0][2]
            pos[2] += bottom_before - bottom_after + KNOCK_CLEARANCE_M
            world.set_object_pose(obj, pos, quat)
            if _deepest_penetration_m(world.data, geoms) <= KNOCK_MAX_PENETRATION_M:
                break
        self.time_s, self.obj = world.time_s, obj


def _deepest_penetration_m(data: mujoco.MjData, geoms: np.ndarray) -> float:
    """Deepest penetration (positive metres) of a contact of ``geoms`` in ``data``."""
    n = data.ncon
    if n == 0:
        return 0.0
    mine = np.isin(data.contact.geom1[:n], geoms) | np.isin(data.contact.geom2[:n], geoms)
    return float(max(0.0, -data.contact.dist[:n][mine].min(initial=0.0)))


class FaultState(EpisodeHook):
    """Injects one frame-fault kind into an episode and labels each moment of it.

    Args:
        kind: The frame fault to produce (``none`` injects nothing).
        at_s: When the fault is armed.
        rng: The fault's own stream (placement error, human jitter, knock-over draws).
        dwell_s: How long a disturbing human's hand stays (``human_near``).
    """

    def __init__(
        self, kind: FrameFault, at_s: float, rng: np.random.Generator, dwell_s: float = 3.0
    ) -> None:
        self.kind = kind
        self.dwell_s = dwell_s
        self.effect_s: float | None = None
        self._away_s: tuple[float, float] | None = None  # human_near: away from home
        self._fault: Fault | None = None
        self._knock: KnockOver | None = None
        if kind == "dropped":
            self._fault = make_fault("object_drop", at_s, rng)
        elif kind == "misplaced":
            self._fault = make_fault("placement_noise", at_s, rng)
        elif kind == "human_near":
            mode = ("intercept", "obstruct")[int(rng.integers(2))]
            self._fault = make_fault("external_disturbance", at_s, rng, mode=mode, dwell_s=dwell_s)
        elif kind == "knocked_over":
            self._knock = KnockOver(at_s, rng)
        elif kind != "none":
            raise ValueError(f"Unknown frame fault {kind!r}; expected one of {FRAME_FAULTS}")

    @property
    def detail(self) -> str:
        """What happened (empty before the fault took effect)."""
        if self._fault is not None and self._fault.event is not None:
            return self._fault.event.detail
        if self._knock is not None and self._knock.obj is not None:
            return f"{self._knock.obj} knocked over"
        return ""

    def on_tick(self, runner: PlanRunner) -> None:
        hook: EpisodeHook | None = self._fault or self._knock
        if hook is not None:
            hook.on_tick(runner)
        if self.effect_s is not None:
            return
        if self._knock is not None and self._knock.time_s is not None:
            self.effect_s = self._knock.time_s
        elif self._fault is not None and self._fault.event is not None:
            if self.kind == "dropped":
                self.effect_s = self._fault.event.time_s
            elif self.kind == "human_near":
                start_s = self._fault.event.time_s
                self.effect_s = start_s + HUMAN_WALK_S  # the hand arrives
                self._away_s = (start_s, self.effect_s + self.dwell_s + HUMAN_WALK_S)

    def on_step_end(self, runner: PlanRunner) -> None:
        if self._fault is not None:
            self._fault.on_step_end(runner)
        event = self._fault.event if self._fault is not None else None
        if (
            self.kind == "misplaced"
            and self.effect_s is None
            and event is not None
            and runner.step_index == event.step_index
        ):
            self.effect_s = runner.world.time_s  # the offset place motion let go

    def label(self, time_s: float) -> FrameFault:
        """The fault state at ``time_s``: the kind once it took effect (``human_near``: while
        the human is away from its home pose), else ``none``."""
        if self.kind == "human_near":
            away = self._away_s
            inside = away is not None and away[0] - 1e-9 <= time_s <= away[1] + 1e-9
            return "human_near" if inside else "none"
        if self.effect_s is None or time_s < self.effect_s - 1e-9:
            return "none"
        return self.kind
