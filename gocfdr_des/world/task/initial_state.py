"""Seeded randomisation of a task's initial state, and the world it starts from.

Seeds randomise each object's initial pose: planar offset uniform in
``[-INIT_JITTER_XY_M, +INIT_JITTER_XY_M]`` per axis and yaw uniform in
``[-INIT_JITTER_YAW_RAD, +INIT_JITTER_YAW_RAD]``.
"""

from __future__ import annotations

import mujoco
import numpy as np

from gocfdr_des.world.task.specs import task_spec
from gocfdr_des.world.world import World

__all__ = ["INIT_JITTER_XY_M", "INIT_JITTER_YAW_RAD", "make_world", "randomise_initial_state"]

INIT_JITTER_XY_M = 0.015
"""Half-range of the uniform planar offset of each object's initial position."""
INIT_JITTER_YAW_RAD = 0.1
"""Half-range of the uniform initial yaw of each object."""


def randomise_initial_state(world: World, rng: np.random.Generator) -> None:
    """Jitter every object's planar position and yaw (see the module docstring)."""
    for obj in world.layout.objects:
        adr = world.free_joint_qpos_adr(obj)
        pos = world.data.qpos[adr : adr + 3].copy()
        pos[:2] += rng.uniform(-INIT_JITTER_XY_M, INIT_JITTER_XY_M, size=2)
        yaw = rng.uniform(-INIT_JITTER_YAW_RAD, INIT_JITTER_YAW_RAD)
        dq = np.empty(4)
        mujoco.mju_axisAngle2Quat(dq, np.array([0.0, 0.0, 1.0]), yaw)
        quat = np.empty(4)
        mujoco.mju_mulQuat(quat, dq, world.data.qpos[adr + 3 : adr + 7].copy())
        world.set_object_pose(obj, pos, quat)


def make_world(task: str, seed: int) -> World:
    """World of ``task`` with the initial state randomised from ``seed``."""
    world = World.from_scene(task_spec(task).scene)
    randomise_initial_state(world, np.random.default_rng(seed))
    return world
