"""Collision filtering of the scenes: the excluded link pairs of one arm never touch.

:func:`gocfdr_des.world.scenes.arm_self_collision_pairs` removes MuJoCo's collision
tests between the links of one arm; the claim is that they never find a contact, so the
physics is bit for bit the same. These tests build the scene with and without the exclusions
and compare a whole nominal plan, state by state.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from gocfdr_des.world import scenes
from gocfdr_des.world.runner import PlanRunner
from gocfdr_des.world.task.initial_state import randomise_initial_state
from gocfdr_des.world.task.plans import nominal_plan
from gocfdr_des.world.world import World


def test_excluded_pairs_are_neither_parent_child_nor_the_two_pads() -> None:
    model, _ = scenes.build_model("workpiece_sorting")
    pairs = scenes.arm_self_collision_pairs()
    bodies = {name: model.body(f"arm/{name}").id for name in scenes.ARM_COLLISION_BODIES}
    for a, b in pairs:
        ia, ib = bodies[a], bodies[b]
        assert model.body_parentid[ia] != ib and model.body_parentid[ib] != ia, (a, b)
    pads = (scenes.GRIPPER_PREFIX + "right_pad", scenes.GRIPPER_PREFIX + "left_pad")
    assert pads not in pairs and pads[::-1] not in pairs
    # 8 bodies: 28 pairs, less 5 parent-child links of the UR5e chain and the pad pair
    assert len(pairs) == 28 - 5 - 1 == len(set(pairs))
    for name, body in bodies.items():  # each listed body has a colliding geom
        geoms = np.flatnonzero(model.geom_bodyid == body)
        assert (model.geom_contype[geoms] | model.geom_conaffinity[geoms]).any(), name


def test_each_arm_gets_the_exclusions_once() -> None:
    spec_on, layout = scenes.build_spec("grocery_packing", arm_self_collision=True)
    spec_off, _ = scenes.build_spec("grocery_packing")
    assert len(spec_off.excludes) - len(spec_on.excludes) == len(layout.robots) * len(
        scenes.arm_self_collision_pairs()
    )


def _nominal_run(arm_self_collision: bool) -> tuple[str, set[tuple[str, str]]]:
    model, layout = scenes.build_model("grocery_packing", arm_self_collision)
    world = World(model, layout)
    randomise_initial_state(world, np.random.default_rng(0))
    digest = hashlib.sha256()
    touching: set[tuple[str, str]] = set()

    runner = PlanRunner(world, nominal_plan(world, "grocery_packing"))

    def record() -> None:  # after every control period
        data = world.data
        digest.update(data.qpos.tobytes())
        digest.update(data.qvel.tobytes())
        for g1, g2 in data.contact.geom[: data.ncon].tolist():
            b1, b2 = model.geom_bodyid[g1], model.geom_bodyid[g2]
            touching.add((model.body(b1).name, model.body(b2).name))

    runner.physics_stepped = record  # type: ignore[method-assign]
    runner.run()
    return digest.hexdigest(), touching


@pytest.mark.slow
def test_exclusions_leave_a_whole_nominal_plan_bit_identical() -> None:
    with_tests, touching = _nominal_run(arm_self_collision=True)
    without, _ = _nominal_run(arm_self_collision=False)
    assert with_tests == without
    excluded = {
        frozenset((f"{robot}/{a}", f"{robot}/{b}"))
        for robot in ("left", "right")
        for a, b in scenes.arm_self_collision_pairs()
    }
    assert not excluded & {frozenset(pair) for pair in touching}
    assert any("pad" in a or "pad" in b for a, b in touching)  # the recorder sees contacts
