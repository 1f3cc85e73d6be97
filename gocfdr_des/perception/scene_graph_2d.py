"""A 2D scene graph: image-plane relations of the camera's visible instances (paper Sec. V-E).

The paper's ablation replaces GoC's 3D-SG by a 2D-SG generated from the RGB image (Faster
R-CNN boxes and their image-plane relations, "above" or "right"), which keeps the layout in
the image but loses depth. Here the boxes are the exact ones of the rendered instance mask
of each scene-graph node (the detector's best case): a node with fewer than
:data:`MIN_VISIBLE_PX` visible pixels is not detected. The 3D-SG's node pairs are kept
(:attr:`~gocfdr_des.world.scene_graph.SceneGraphBuilder.pairs`); a pair whose boxes lie more
than :data:`NEAR_GAP_FRACTION` of the image width apart gets no edge, as the 3D-SG drops
far pairs. Otherwise the pair gets one relation:

``overlapping``            the two boxes intersect (one may occlude the other: a gripper
                           over a workpiece, grasped or not, looks the same);
``left of`` / ``right of``  the subject's box centre is farther from the other's along u
                           than along v, on that side;
``above`` / ``below``      otherwise, by the sign of the v offset (v grows downwards).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gocfdr_des.perception.camera import RgbdCamera
from gocfdr_des.scenario.perception_schema import RgbdCameraConfig
from gocfdr_des.world.scene_graph import SceneGraphBuilder
from gocfdr_des.world.triplets import Triplet
from gocfdr_des.world.world import World

__all__ = [
    "MIN_VISIBLE_PX",
    "NEAR_GAP_FRACTION",
    "RELATIONS_2D",
    "ImageBox",
    "SceneGraph2DBuilder",
    "image_relation",
    "instance_boxes",
]

MIN_VISIBLE_PX = 20
"""Visible pixels below which an instance counts as undetected."""
NEAR_GAP_FRACTION = 0.04
"""Box gap (fraction of the image width) beyond which a pair gets no edge."""
RELATIONS_2D = ("overlapping", "left of", "right of", "above", "below")
"""The image-plane relations, in the order they are tried."""


@dataclass(frozen=True)
class ImageBox:
    """An instance's pixel box: inclusive corners (u0, v0) - (u1, v1)."""

    u0: float
    v0: float
    u1: float
    v1: float

    @property
    def centre(self) -> tuple[float, float]:
        return (self.u0 + self.u1) / 2.0, (self.v0 + self.v1) / 2.0

    def gap_px(self, other: ImageBox) -> float:
        """Chebyshev gap between the boxes (0 where they touch or intersect)."""
        du = max(other.u0 - self.u1, self.u0 - other.u1, 0.0)
        dv = max(other.v0 - self.v1, self.v0 - other.v1, 0.0)
        return max(du, dv)

    def intersects(self, other: ImageBox) -> bool:
        return not (
            self.u1 < other.u0 or other.u1 < self.u0 or self.v1 < other.v0 or other.v1 < self.v0
        )


def instance_boxes(instance_ids: np.ndarray, count: int) -> dict[int, ImageBox]:
    """The box of each instance id 1..count with at least :data:`MIN_VISIBLE_PX` pixels."""
    boxes: dict[int, ImageBox] = {}
    for k in range(1, count + 1):
        vs, us = np.nonzero(instance_ids == k)
        if vs.size >= MIN_VISIBLE_PX:
            boxes[k] = ImageBox(float(us.min()), float(vs.min()), float(us.max()), float(vs.max()))
    return boxes


def image_relation(subject: ImageBox, other: ImageBox) -> str:
    """The image-plane relation of ``subject`` to ``other`` (see the module's rules)."""
    if subject.intersects(other):
        return "overlapping"
    (su, sv), (ou, ov) = subject.centre, other.centre
    if abs(su - ou) >= abs(sv - ov):
        return "left of" if su < ou else "right of"
    return "above" if sv < ov else "below"


class SceneGraph2DBuilder:
    """2D scene graphs of one world from its ``rgbd`` camera (one renderer, made once)."""

    def __init__(self, world: World, camera: RgbdCameraConfig | None = None) -> None:
        self.graph_3d = SceneGraphBuilder(world)
        nodes: Sequence = self.graph_3d.nodes
        self.camera = RgbdCamera(world, camera or RgbdCameraConfig(), [n.name for n in nodes])
        self.near_gap_px = NEAR_GAP_FRACTION * self.camera.config.width_px

    def triplets(self) -> list[Triplet]:
        """The relations of the current physics state, sorted as the 3D-SG's text."""
        nodes = self.graph_3d.nodes
        boxes = instance_boxes(self.camera.render_instances(), len(nodes))
        out = []
        for i, j in self.graph_3d.pairs:
            a, b = boxes.get(i + 1), boxes.get(j + 1)
            if a is None or b is None or a.gap_px(b) > self.near_gap_px:
                continue
            out.append(Triplet(nodes[i].caption, image_relation(a, b), nodes[j].caption))
        return sorted(out)

    def to_text(self) -> str:
        """One ``(subject, relation, object)`` per line, as the 3D-SG's uplink text."""
        return "\n".join(t.text() for t in self.triplets())
