"""Shared fixtures of the perception tests: one small camera on a workpiece-sorting world."""

from __future__ import annotations

import pytest

import gocfdr_des.cosim  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
from gocfdr_des.perception.camera import RgbdCamera
from gocfdr_des.scenario.perception_schema import RgbdCameraConfig
from gocfdr_des.world.scene_graph import SceneGraphBuilder
from gocfdr_des.world.world import World


@pytest.fixture(scope="session")
def _sorting_session():
    """One workpiece-sorting world with its builder and a 160 x 120 px camera per session."""
    world = World.from_scene("workpiece_sorting")
    builder = SceneGraphBuilder(world)
    camera = RgbdCamera(
        world, RgbdCameraConfig(width=160, height=120), [n.name for n in builder.nodes]
    )
    yield world, builder, camera
    camera.close()


@pytest.fixture
def sorting_camera(_sorting_session):
    """(world, builder, camera) of the workpiece-sorting cell, reset to its nominal state."""
    _sorting_session[0].reset()
    return _sorting_session
