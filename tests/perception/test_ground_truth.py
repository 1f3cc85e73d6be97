"""True top-view outlines from the geoms (closed forms) and relations by node name."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from gocfdr_des.perception.ground_truth import (
    CIRCLE_POINTS,
    body_outline,
    node_records,
    object_points_m,
    relations_by_name,
)
from gocfdr_des.world.scene_graph import SceneGraphBuilder
from gocfdr_des.world.world import World


def _area(ring: np.ndarray) -> float:
    x, y = ring[:-1, 0], ring[:-1, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


@pytest.fixture(scope="module")
def grocery() -> World:
    return World.from_scene("grocery_packing")


def test_rotated_box_outline_is_its_rectangle(sorting_camera):
    world, _, _ = sorting_camera
    world.reset()
    quat = np.empty(4)
    mujoco.mju_axisAngle2Quat(quat, np.array([0.0, 0.0, 1.0]), 0.4)
    world.set_object_pose("red_workpiece", np.array([0.1, 0.05, 0.775]), quat)
    ring, z_min, z_max = body_outline(world, world.body_id("red_workpiece"))
    assert np.array_equal(ring[0], ring[-1]) and len(ring) == 5  # closed rectangle
    assert _area(ring) == pytest.approx(0.05 * 0.05, rel=1e-9)  # counter-clockwise: > 0
    assert ring[:-1].mean(axis=0) == pytest.approx([0.1, 0.05], abs=1e-9)
    edge = ring[1] - ring[0]
    assert abs(math.atan2(edge[1], edge[0]) % (math.pi / 2) - 0.4) < 1e-9
    assert (z_min, z_max) == pytest.approx((0.75, 0.80))
    world.reset()


def test_cylinder_outline_is_its_circle_and_height(grocery):
    ring, z_min, z_max = body_outline(grocery, grocery.body_id("cup"))
    r = 0.034  # models/cosim/grocery_packing.xml
    polygon = 0.5 * CIRCLE_POINTS * r**2 * math.sin(2 * math.pi / CIRCLE_POINTS)
    assert _area(ring) == pytest.approx(polygon, rel=1e-6)
    centre = grocery.body_pos_m("cup")
    assert np.linalg.norm(ring - centre[:2], axis=1) == pytest.approx(np.full(len(ring), r))
    assert (z_min, z_max) == pytest.approx((centre[2] - 0.045, centre[2] + 0.045))


def test_multi_geom_body_outline_is_the_hull_of_its_geoms(grocery):
    # the milk carton's visual band (0.0285 half-width) is wider than its body (0.028)
    ring, _, _ = body_outline(grocery, grocery.body_id("milk_carton"))
    assert _area(ring) == pytest.approx((2 * 0.0285) ** 2, rel=1e-6)


def test_relations_use_node_names(grocery):
    builder = SceneGraphBuilder(grocery)
    graph = builder.compute()
    relations = relations_by_name(graph)
    names = {n.name for n in builder.nodes}
    assert relations and all(s in names and o in names for s, _, o in relations)
    assert ["cup", "standing on", "table"] in relations
    records = node_records(builder)
    assert [r["id"] for r in records] == list(range(1, len(builder.nodes) + 1))
    assert {r["name"]: r["kind"] for r in records}["left"] == "robot"


def test_object_points_of_the_table_lie_on_its_top(sorting_camera):
    world, builder, camera = sorting_camera
    world.reset()
    truth = camera.render_truth()
    table = [n.name for n in builder.nodes].index("table") + 1
    points = object_points_m(
        truth.depth_m, truth.instance_ids, table, camera.intrinsics.matrix, camera.cam_to_world()
    )
    assert len(points) > 1000
    assert points[:, 2] == pytest.approx(np.full(len(points), 0.75), abs=2e-4)
    assert np.all(np.abs(points[:, 0]) <= 0.8 + 1e-3) and np.all(np.abs(points[:, 1]) <= 0.5 + 1e-3)
