"""The 2D scene graph (the paper's Sec. V-E ablation): image-plane rules on hand-made boxes,
instance boxes that hold the pinhole projection of each body, and the depth it loses."""

from __future__ import annotations

import numpy as np
import pytest

from gocfdr_des.perception.camera import project_points
from gocfdr_des.perception.scene_graph_2d import (
    MIN_VISIBLE_PX,
    RELATIONS_2D,
    ImageBox,
    SceneGraph2DBuilder,
    image_relation,
    instance_boxes,
)
from gocfdr_des.world.scene_graph import SceneGraphBuilder
from gocfdr_des.world.triplets import Triplet
from gocfdr_des.world.world import World

CUBE_HALF_M = 0.025


@pytest.mark.parametrize(
    ("subject", "other", "relation"),
    [
        (ImageBox(0, 0, 10, 10), ImageBox(5, 5, 20, 20), "overlapping"),
        (ImageBox(0, 0, 10, 10), ImageBox(10, 10, 20, 20), "overlapping"),  # corners touch
        (ImageBox(0, 40, 10, 50), ImageBox(30, 45, 40, 55), "left of"),
        (ImageBox(30, 45, 40, 55), ImageBox(0, 40, 10, 50), "right of"),
        (ImageBox(0, 0, 10, 10), ImageBox(2, 30, 12, 40), "above"),  # v grows downwards
        (ImageBox(2, 30, 12, 40), ImageBox(0, 0, 10, 10), "below"),
    ],
)
def test_image_plane_relation_rules(subject, other, relation) -> None:
    assert image_relation(subject, other) == relation
    assert relation in RELATIONS_2D


def test_instance_boxes_are_mask_extents_and_tiny_masks_go_undetected() -> None:
    ids = np.zeros((40, 60), dtype=np.int32)
    ids[5:15, 20:31] = 1  # 110 pixels
    ids[30, 0 : MIN_VISIBLE_PX - 1] = 2  # one pixel short of detection
    boxes = instance_boxes(ids, 3)
    assert boxes == {1: ImageBox(20.0, 5.0, 30.0, 14.0)}
    assert boxes[1].gap_px(ImageBox(40, 5, 50, 14)) == 10.0


def _place(world: World, obj: str, x: float, y: float, z: float) -> None:
    world.set_object_pose(obj, np.array([x, y, z]), np.array([1.0, 0.0, 0.0, 0.0]))


def test_each_visible_box_lies_within_the_projection_of_its_body(sorting_world: World) -> None:
    """The rendered instance boxes agree with the pinhole model: a workpiece's visible box
    lies within the box of its cube's eight projected corners (the arm may hide a part),
    and the unhidden part is most of it (at least a third of the projected width)."""
    sorting_world.reset()
    builder = SceneGraph2DBuilder(sorting_world)
    camera = builder.camera
    names = [n.name for n in builder.graph_3d.nodes]
    boxes = instance_boxes(camera.render_instances(), len(names))
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    for colour in ("red", "green", "blue"):
        body = f"{colour}_workpiece"
        corners_m = sorting_world.body_pos_m(body) + CUBE_HALF_M * signs
        uv, _ = project_points(corners_m, camera.intrinsics, camera.cam_to_world())
        box = boxes[names.index(body) + 1]
        assert uv[:, 0].min() - 1 <= box.u0 and box.u1 <= uv[:, 0].max() + 1
        assert uv[:, 1].min() - 1 <= box.v0 and box.v1 <= uv[:, 1].max() + 1
        assert box.u1 - box.u0 >= (uv[:, 0].max() - uv[:, 0].min()) / 3


def test_a_cube_inside_a_container_only_overlaps_it_in_the_image(sorting_world: World) -> None:
    sorting_world.reset()
    x, y, z = sorting_world.body_pos_m("blue_container")
    _place(sorting_world, "blue_workpiece", x, y, z + 0.008 + CUBE_HALF_M + 1e-3)
    sorting_world.run_for(0.3)
    graph_3d = SceneGraphBuilder(sorting_world).compute()
    triplets = SceneGraph2DBuilder(sorting_world).triplets()
    assert graph_3d.has(Triplet("blue workpiece", "inside", "blue container"))
    assert Triplet("blue workpiece", "overlapping", "blue container") in triplets
    assert {t.relation for t in triplets} <= set(RELATIONS_2D)


def test_depth_is_lost_a_cube_under_the_gripper_or_on_its_pad_look_alike(
    sorting_world: World,
) -> None:
    """The paper's example: in the image the gripper over a workpiece overlaps it whether it
    holds it or not. A cube hanging 6 cm below the open gripper and one pressed against a
    finger pad get different 3D relations with the robot but the same 2D one."""
    sorting_world.reset()
    data, robot = sorting_world.data, sorting_world.robots["arm"]
    pads = np.vstack([data.geom_xpos[robot.left_pad_geoms], data.geom_xpos[robot.right_pad_geoms]])
    below = pads.mean(axis=0) - np.array([0.0, 0.0, 0.06 + CUBE_HALF_M])
    relations = []
    for centre in (below, data.geom_xpos[robot.left_pad_geoms].mean(axis=0)):
        _place(sorting_world, "red_workpiece", *centre)
        graph_3d = SceneGraphBuilder(sorting_world).compute()
        relations.append(
            (
                {t.relation for t in graph_3d.relations_of("red workpiece") if "robot" in t},
                {t.relation for t in SceneGraph2DBuilder(sorting_world).triplets()
                 if "red workpiece" in t and "robot" in t},
            )
        )  # fmt: skip
    (hover_3d, hover_2d), (pad_3d, pad_2d) = relations
    assert hover_3d != pad_3d
    assert hover_2d == pad_2d == {"overlapping"}
