"""Ground truth of a rendered frame, from the physics state (perception contract).

- nodes: the scene-graph nodes of :class:`~gocfdr_des.world.scene_graph.SceneGraphBuilder`
  (objects, robots, fixtures, human), instance id ``k`` for the ``k``-th;
- relations: the builder's exact graph (no :class:`PerceptionNoise`), with node names in
  place of captions;
- outlines: each object's and fixture's true top-view outline, the convex hull in the world
  x-y plane of its rendered geoms (box: its 8 corners, a rotated rectangle seen from above;
  cylinder: its two rim circles; sphere and capsule: discs of the radius around the centre /
  the segment ends; mesh: its vertices), with the exact z range of those geoms.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from scipy.spatial import ConvexHull

from gocfdr_des.world.scene_graph import SceneGraph, SceneGraphBuilder
from gocfdr_des.world.world import World

__all__ = [
    "CIRCLE_POINTS",
    "Outline",
    "body_outline",
    "node_records",
    "object_points_m",
    "relations_by_name",
]

CIRCLE_POINTS = 48
"""Points per circle of a round geom's outline (chord error r (1 - cos(pi / 48)) = 0.2 % r)."""
_VISIBLE_GROUPS = 3  # MuJoCo renders geom groups 0-2 by default

Outline = tuple[np.ndarray, float, float]
"""(outline_xy_m (M, 2) float64 closed: last vertex = first, z_min_m, z_max_m)."""


def node_records(builder: SceneGraphBuilder) -> list[dict[str, object]]:
    """``{"id", "name", "caption", "kind"}`` of every node, ids from 1 in builder order."""
    return [
        {"id": k, "name": n.name, "caption": n.caption, "kind": n.kind}
        for k, n in enumerate(builder.nodes, start=1)
    ]


def relations_by_name(graph: SceneGraph) -> list[list[str]]:
    """The graph's triplets as ``[subject_name, relation, object_name]`` (sorted)."""
    by_caption = {n.caption: n.name for n in graph.nodes}
    return sorted([by_caption[t.subject], t.relation, by_caption[t.object]] for t in graph.triplets)


def object_points_m(
    depth_m: np.ndarray,
    instance_ids: np.ndarray,
    instance: int,
    k: np.ndarray,
    cam_to_world: np.ndarray,
) -> np.ndarray:
    """World points (N, 3) of the pixels of ``instance`` with a depth (> 0): the inverse
    pinhole ``(x, y) = z ((u - cx) / fx, (v - cy) / fy)`` in the OpenCV camera frame, then
    ``cam_to_world``. With the true depth these are the object's ground-truth surface points.
    """
    rows, cols = np.nonzero((instance_ids == instance) & (depth_m > 0))
    z = depth_m[rows, cols].astype(np.float64)
    cam = np.stack([(cols - k[0, 2]) / k[0, 0] * z, (rows - k[1, 2]) / k[1, 1] * z, z], axis=1)
    return cam @ cam_to_world[:3, :3].T + cam_to_world[:3, 3]


def _circle(centre: np.ndarray, axis: np.ndarray, radius: float) -> np.ndarray:
    """Points of the circle of ``radius`` around ``centre`` in the plane normal to ``axis``."""
    axis = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    t = np.linspace(0.0, 2.0 * math.pi, CIRCLE_POINTS, endpoint=False)
    return centre + radius * (np.outer(np.cos(t), e1) + np.outer(np.sin(t), e2))


def _flat_disc(centre: np.ndarray, radius: float) -> np.ndarray:
    """A sphere's top-view outline: the horizontal circle through its centre."""
    return _circle(centre, np.array([0.0, 0.0, 1.0]), radius)


def _geom_points(
    model: mujoco.MjModel, data: mujoco.MjData, geom: int
) -> tuple[np.ndarray, float, float] | None:
    """World points whose x-y hull is the geom's top-view outline, and its exact z range."""
    kind = int(model.geom_type[geom])
    size = model.geom_size[geom]
    pos = data.geom_xpos[geom]
    rot = data.geom_xmat[geom].reshape(3, 3)
    axis = rot[:, 2]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        pts = pos + (signs * size[:3]) @ rot.T
        return pts, float(pts[:, 2].min()), float(pts[:, 2].max())
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        r, h = float(size[0]), float(size[1])
        pts = np.vstack([_circle(pos + s * h * axis, axis, r) for s in (-1.0, 1.0)])
        half_z = h * abs(axis[2]) + r * math.sqrt(max(0.0, 1.0 - axis[2] ** 2))
        return pts, float(pos[2] - half_z), float(pos[2] + half_z)
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        r = float(size[0])
        return _flat_disc(pos, r), float(pos[2] - r), float(pos[2] + r)
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        r, h = float(size[0]), float(size[1])
        ends = [pos - h * axis, pos + h * axis]
        pts = np.vstack([_flat_disc(e, r) for e in ends])
        half_z = h * abs(axis[2]) + r
        return pts, float(pos[2] - half_z), float(pos[2] + half_z)
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        mesh = int(model.geom_dataid[geom])
        start, count = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
        pts = pos + model.mesh_vert[start : start + count].astype(np.float64) @ rot.T
        return pts, float(pts[:, 2].min()), float(pts[:, 2].max())
    if kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        # bounded by its axis-aligned box in the geom frame (conservative)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        pts = pos + (signs * size[:3]) @ rot.T
        return pts, float(pts[:, 2].min()), float(pts[:, 2].max())
    return None  # planes and height fields have no bounded outline


def body_outline(world: World, body: int) -> Outline:
    """The top-view outline (convex hull, counter-clockwise, closed) and z range of ``body``.

    Uses the body's rendered geoms (groups 0-2, not fully transparent); a body without such
    geoms falls back to all its geoms.
    """
    model, data = world.model, world.data
    geoms = np.flatnonzero(model.geom_bodyid == body)
    shown = geoms[(model.geom_group[geoms] < _VISIBLE_GROUPS) & (model.geom_rgba[geoms, 3] > 0)]
    parts = [
        p
        for p in (_geom_points(model, data, int(g)) for g in (shown if shown.size else geoms))
        if p
    ]
    if not parts:
        raise ValueError(f"Body {model.body(body).name!r} has no geom with a bounded outline")
    pts = np.vstack([p[0] for p in parts])[:, :2]
    hull = ConvexHull(pts)
    ring = pts[hull.vertices]  # counter-clockwise for 2-D input
    ring = np.vstack([ring, ring[:1]])
    return ring, min(p[1] for p in parts), max(p[2] for p in parts)
