"""Geometric predicates on the physics state: support heights, held, inside, standing on.

The success check (:mod:`.success`) and the recovery planners
(:mod:`gocfdr_des.cosim.planners`) share them. ``why_not_inside`` and
``why_not_standing_on`` return ``None`` when the relation holds, else a sentence saying why
it does not.
"""

from __future__ import annotations

import numpy as np

from gocfdr_des.world.geometry import (
    body_aabb_m,
    body_collision_geoms,
    geom_aabbs_m,
    tilt_rad,
)
from gocfdr_des.world.task.specs import Relation
from gocfdr_des.world.world import World

__all__ = [
    "MAX_TILT_RAD",
    "SUPPORT_TOL_M",
    "WALL_TOL_M",
    "half_height_m",
    "is_held",
    "support_top_z_m",
    "why_not_inside",
    "why_not_related",
    "why_not_standing_on",
]

MAX_TILT_RAD = np.deg2rad(10.0)
"""Stable stacking: each parcel's tilt from upright stays below this."""
SUPPORT_TOL_M = 0.012
"""Vertical tolerance between an object's bottom and its support's top."""
WALL_TOL_M = 0.012
"""Containers' and bin's walls: an item must lie this far inside their outer AABB."""


def _geoms(world: World, body: str) -> np.ndarray:
    return body_collision_geoms(world.model, [world.body_id(body)])


def support_top_z_m(world: World, body: str) -> float:
    """Top of a body's lowest collision geom: table top, container or bin floor, pallet deck,
    or the top of a parcel."""
    geoms = _geoms(world, body)
    centres, halves = geom_aabbs_m(world.model, world.data, geoms)
    lowest = int(np.argmin(centres[:, 2] - halves[:, 2]))
    return float(centres[lowest, 2] + halves[lowest, 2])


def half_height_m(world: World, body: str) -> float:
    """Half the height of the world AABB of ``body``'s collision geoms."""
    lo, hi = body_aabb_m(world.model, world.data, _geoms(world, body))
    return float(hi[2] - lo[2]) / 2.0


def is_held(world: World, obj: str) -> bool:
    """Whether an active grasp weld holds ``obj``."""
    body = world.body_id(obj)
    return any(int(world.model.eq_obj2id[w]) == body for w in world.active_welds())


def why_not_inside(world: World, obj: str, container: str) -> str | None:
    """None if ``obj`` lies within ``container``'s walls on its floor, else why not."""
    lo, hi = body_aabb_m(world.model, world.data, _geoms(world, obj))
    c_lo, c_hi = body_aabb_m(world.model, world.data, _geoms(world, container))
    floor = support_top_z_m(world, container)
    margin = WALL_TOL_M
    if np.any(lo[:2] < c_lo[:2] + margin) or np.any(hi[:2] > c_hi[:2] - margin):
        return f"{obj} is not within the walls of {container}"
    if abs(lo[2] - floor) > SUPPORT_TOL_M:
        return f"{obj} bottom at {lo[2]:.3f} m is not on the floor of {container} ({floor:.3f} m)"
    return None


def why_not_standing_on(world: World, obj: str, support: str) -> str | None:
    """None if ``obj`` stands upright on top of ``support``, else why not."""
    lo, hi = body_aabb_m(world.model, world.data, _geoms(world, obj))
    s_lo, s_hi = body_aabb_m(world.model, world.data, _geoms(world, support))
    centre = (lo + hi) / 2
    if np.any(centre[:2] < s_lo[:2]) or np.any(centre[:2] > s_hi[:2]):
        return f"{obj} centre is not above {support}"
    if abs(lo[2] - s_hi[2]) > SUPPORT_TOL_M:
        return f"{obj} bottom at {lo[2]:.3f} m is not on {support} top ({s_hi[2]:.3f} m)"
    tilt = tilt_rad(world.body_quat(obj))
    if tilt > MAX_TILT_RAD:
        return f"{obj} tilts {np.rad2deg(tilt):.1f} deg > {np.rad2deg(MAX_TILT_RAD):.0f} deg"
    return None


def why_not_related(world: World, obj: str, relation: Relation, support: str) -> str | None:
    """:func:`why_not_inside` or :func:`why_not_standing_on`, as ``relation`` says."""
    if relation == "inside":
        return why_not_inside(world, obj, support)
    return why_not_standing_on(world, obj, support)
