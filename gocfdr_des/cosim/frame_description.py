"""The textual baseline's scene description made from a rendered frame (paper Sec. III-B,
V-B): what a vision-language model's description of the image carries.

:class:`FrameDescriber` renders the cell's ``rgbd`` camera
(:class:`~gocfdr_des.perception.camera.RgbdCamera`, depth with the stated noise model),
back-projects each object's pixels with the renderer's instance masks
(:func:`~gocfdr_des.perception.backproject.back_project`) and takes the centroid of the
visible points as the object's position; an object with fewer than
:data:`MIN_VISIBLE_POINTS` points is "not visible". The relations are those of the
scene graph of the same state (:class:`~gocfdr_des.world.scene_graph.SceneGraphBuilder`,
without perception noise: the VLM's own errors are its check's detection probability)
that :data:`~gocfdr_des.cosim.planners.description.DESCRIBED_RELATIONS` lists. The text
(:func:`~gocfdr_des.cosim.planners.description.description_text`) rounds the positions to
``cosim.text_description.position_resolution``.

Assumed, not measured: that a VLM localises an object to its visible surface's centroid
before rounding, and names support and grasp relations correctly.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gocfdr_des.cosim.planners.description import (
    DESCRIBED_RELATIONS,
    ObjectDescription,
    description_text,
)
from gocfdr_des.perception.backproject import back_project
from gocfdr_des.perception.types import InstanceMasks, RgbdFrame
from gocfdr_des.world.scene_graph import SceneGraph, SceneGraphBuilder
from gocfdr_des.world.triplets import caption_of
from gocfdr_des.world.world import World

if TYPE_CHECKING:
    from gocfdr_des.scenario.cosim_schema import TextDescriptionConfig
    from gocfdr_des.scenario.perception_schema import RgbdCameraConfig

__all__ = ["MIN_VISIBLE_POINTS", "FrameDescriber", "describe_frame"]

MIN_VISIBLE_POINTS = 20
"""Fewest back-projected points (5 mm voxels) of an object that the description places
(about 5 cm^2 of visible surface); fewer: "not visible"."""

_VOXEL_M = 0.005


def describe_frame(frame: RgbdFrame, graph: SceneGraph, world: World, resolution_m: float) -> str:
    """The description of ``frame`` (nodes: the scene's objects) with ``graph``'s support
    and grasp relations, positions rounded to ``resolution_m``."""
    masks = InstanceMasks.of_renderer(frame.instance_ids, frame.nodes)
    clouds = back_project(frame.depth_m, frame.intrinsics, masks, frame.cam_to_world, _VOXEL_M)
    seen = {c.label: c.points_m for c in clouds if len(c.points_m) >= MIN_VISIBLE_POINTS}
    layout = world.layout
    entries = []
    for obj in layout.objects:
        caption = caption_of(obj, layout)
        relations = tuple(
            (t.relation, t.object if t.subject == caption else t.subject)
            for t in graph.relations_of(caption)
            if t.relation in DESCRIBED_RELATIONS
        )
        points = seen.get(obj)
        xy = None
        if points is not None:
            centre = points.astype(np.float64).mean(axis=0)
            xy = (float(centre[0]), float(centre[1]))
        entries.append(ObjectDescription(caption, xy, relations if xy is not None else ()))
    return description_text(entries, resolution_m)


class FrameDescriber:
    """Descriptions of one episode's world, each from a fresh frame of the ``rgbd`` camera.

    Args:
        world: The episode's world.
        config: The scenario's ``cosim.text_description`` block.
        camera: The scenario's ``cosim.camera`` block (None: its defaults).
        rng: The stream of the frames' depth noise.
    """

    def __init__(
        self,
        world: World,
        config: TextDescriptionConfig,
        camera: RgbdCameraConfig | None,
        rng: np.random.Generator,
    ) -> None:
        from gocfdr_des.perception.camera import RgbdCamera
        from gocfdr_des.scenario.perception_schema import RgbdCameraConfig

        self.world = world
        self.config = config
        self.rng = rng
        self.camera = RgbdCamera(world, camera or RgbdCameraConfig(), world.layout.objects)
        self.graphs = SceneGraphBuilder(world)
        self.frames = 0

    def describe(self) -> str:
        """The description of the current state."""
        frame, _ = self.camera.capture(self.rng)
        self.frames += 1
        return describe_frame(
            frame, self.graphs.compute(), self.world, self.config.position_resolution_m
        )

    def close(self) -> None:
        """Free the camera's GL context."""
        self.camera.close()
