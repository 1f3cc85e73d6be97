"""The knocked-over perturbation and the frame-fault labels."""

from __future__ import annotations

import numpy as np
import pytest

from gocfdr_des.perception.fault_states import KNOCK_PUSH_M, FaultState
from gocfdr_des.world.geometry import tilt_rad
from gocfdr_des.world.runner import PlanRunner
from gocfdr_des.world.task.plans import nominal_plan


def test_knock_over_tips_a_free_object_by_90_degrees_and_labels_it(sorting_camera):
    world, _, _ = sorting_camera
    world.reset()
    runner = PlanRunner(world, nominal_plan(world, "workpiece_sorting"))
    state = FaultState("knocked_over", 0.0, np.random.default_rng(4))
    before = {o: world.body_pos_m(o) for o in world.layout.objects}
    assert state.label(world.time_s) == "none"
    state.on_tick(runner)
    obj = state.detail.removesuffix(" knocked over")
    assert obj in world.layout.objects
    assert tilt_rad(world.body_quat(obj)) == pytest.approx(np.pi / 2, abs=1e-6)
    push = np.linalg.norm((world.body_pos_m(obj) - before[obj])[:2])
    assert push == 0.0 or KNOCK_PUSH_M[0] - 1e-9 <= push <= KNOCK_PUSH_M[1] + 1e-9
    assert state.effect_s == world.time_s and state.label(world.time_s) == "knocked_over"
    world.run_for(0.3)  # it lands without the physics diverging
    world.reset()


def test_unknown_fault_kind_is_refused():
    with pytest.raises(ValueError, match="Unknown frame fault"):
        FaultState("exploded", 0.0, np.random.default_rng(0))  # type: ignore[arg-type]
