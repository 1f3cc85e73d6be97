"""Axis-aligned footprints of bodies at hypothetical poses, for planning on a symbolic state."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from gocfdr_des.world.world import World

__all__ = ["body_frame_box_m", "box_at", "xy_overlap"]


def body_frame_box_m(world: World, body: str) -> tuple[np.ndarray, np.ndarray]:
    """Centre and half-size of ``body``'s collision geoms in the body frame."""
    model = world.model
    geoms = np.flatnonzero(
        (model.geom_bodyid == world.body_id(body))
        & ((model.geom_contype != 0) | (model.geom_conaffinity != 0))
    )
    if geoms.size == 0:
        raise ValueError(f"Body {body!r} has no collision geometry")
    lows, highs = [], []
    rot = np.empty(9)
    for g in geoms:
        mujoco.mju_quat2Mat(rot, model.geom_quat[g])
        r = rot.reshape(3, 3)
        centre = model.geom_pos[g] + r @ model.geom_aabb[g, :3]
        half = np.abs(r) @ model.geom_aabb[g, 3:]
        lows.append(centre - half)
        highs.append(centre + half)
    lo, hi = np.min(lows, axis=0), np.max(highs, axis=0)
    return (lo + hi) / 2.0, (hi - lo) / 2.0


def box_at(
    centre_b: np.ndarray, half_b: np.ndarray, pos_m: np.ndarray, yaw_rad: float
) -> tuple[np.ndarray, np.ndarray]:
    """World AABB of a body-frame box with the body upright at ``pos_m``, yawed."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    centre = np.asarray(pos_m) + rz @ centre_b
    half = np.abs(rz) @ half_b
    return centre - half, centre + half


def xy_overlap(
    a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray], margin_m: float = 0.0
) -> bool:
    """Whether two boxes overlap in x and y (by more than ``-margin_m``)."""
    return bool(np.all(a[0][:2] - margin_m < b[1][:2]) and np.all(b[0][:2] - margin_m < a[1][:2]))
