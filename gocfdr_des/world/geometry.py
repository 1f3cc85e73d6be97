"""Geometry read from the physics state: world-frame AABBs, gaps, contacts, tilt, speed."""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = [
    "aabb_gap_m",
    "aabb_pair_gaps_m",
    "body_aabb_m",
    "body_collision_geoms",
    "body_speed_m_s",
    "contact_geom_pairs",
    "geom_aabbs_m",
    "tilt_rad",
]


def body_collision_geoms(model: mujoco.MjModel, bodies: np.ndarray | list[int]) -> np.ndarray:
    """Collision geoms (contype or conaffinity nonzero, not planes) of ``bodies``."""
    body_set = np.asarray(bodies)
    mask = (
        np.isin(model.geom_bodyid, body_set)
        & ((model.geom_contype != 0) | (model.geom_conaffinity != 0))
        & (model.geom_type != mujoco.mjtGeom.mjGEOM_PLANE)
    )
    return np.flatnonzero(mask)


def geom_aabbs_m(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    geoms: np.ndarray,
    local: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """World-frame axis-aligned boxes of ``geoms``: centres (n, 3) and half-sizes (n, 3).

    The geom's local bounding box (``model.geom_aabb``; ``local``: those rows of it, taken
    once by a caller that asks often) is rotated into the world frame and re-boxed, so the
    result bounds the geom conservatively.
    """
    if local is None:
        local = model.geom_aabb[geoms]
    # take(axis=0): the rows that fancy indexing gives, at a fifth of its cost on small arrays
    rot = data.geom_xmat.take(geoms, axis=0).reshape(-1, 3, 3)
    centres = data.geom_xpos.take(geoms, axis=0) + np.einsum("nij,nj->ni", rot, local[:, :3])
    halves = np.einsum("nij,nj->ni", np.abs(rot), local[:, 3:])
    return centres, halves


def body_aabb_m(
    model: mujoco.MjModel, data: mujoco.MjData, geoms: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Union AABB (lower corner, upper corner) of ``geoms``."""
    centres, halves = geom_aabbs_m(model, data, geoms)
    return (centres - halves).min(axis=0), (centres + halves).max(axis=0)


def aabb_gap_m(
    centres_a: np.ndarray, halves_a: np.ndarray, centres_b: np.ndarray, halves_b: np.ndarray
) -> np.ndarray:
    """Pairwise Euclidean gaps (na, nb) between two sets of boxes (0 where they overlap)."""
    delta = np.abs(centres_a[:, None, :] - centres_b[None, :, :])
    sep = np.maximum(0.0, delta - halves_a[:, None, :] - halves_b[None, :, :])
    return np.sqrt(np.einsum("abk,abk->ab", sep, sep))


def aabb_pair_gaps_m(
    centres: np.ndarray, halves: np.ndarray, first: np.ndarray, second: np.ndarray
) -> np.ndarray:
    """Gaps between the boxes ``first[p]`` and ``second[p]`` of one set, for every pair ``p``.

    Element for element the operations of :func:`aabb_gap_m` (so the same floats), for a list
    of pairs instead of the full matrix (rows gathered with ``take``, the subtractions in
    place: the same values, a third of the time for a scene graph's few hundred pairs).
    """
    sep = np.abs(centres.take(first, axis=0) - centres.take(second, axis=0))
    sep -= halves.take(first, axis=0)
    sep -= halves.take(second, axis=0)
    np.maximum(0.0, sep, out=sep)
    return np.sqrt(np.einsum("pk,pk->p", sep, sep))


def contact_geom_pairs(data: mujoco.MjData) -> np.ndarray:
    """Geom id pairs (ncon, 2) of the active contacts (penetrating or within margin)."""
    n = data.ncon
    if n == 0:
        return np.zeros((0, 2), dtype=int)
    return data.contact.geom[:n].copy()  # (geom1, geom2) per contact, as one array


def tilt_rad(quat: np.ndarray) -> float:
    """Angle between a body's z axis (from a w, x, y, z quaternion) and world z."""
    x, y = float(quat[1]), float(quat[2])
    cos_tilt = 1.0 - 2.0 * (x * x + y * y)
    return float(np.arccos(np.clip(cos_tilt, -1.0, 1.0)))


def body_speed_m_s(model: mujoco.MjModel, data: mujoco.MjData, body: int) -> float:
    """Linear speed of ``body``'s origin in the world frame."""
    vel = np.empty(6)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)
    return float(np.linalg.norm(vel[3:]))
