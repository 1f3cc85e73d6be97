"""Shared fixtures of the co-simulation tests (MuJoCo scenes compile in about a second)."""

from __future__ import annotations

import pytest

import gocfdr_des.cosim  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
from gocfdr_des.world.world import World


@pytest.fixture(scope="module")
def sorting_world() -> World:
    """One workpiece-sorting world per test module; tests reset it as they need."""
    return World.from_scene("workpiece_sorting")
