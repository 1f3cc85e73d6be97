"""Motions: reach, grasp, stop at any tick, durations in simulated seconds."""

from __future__ import annotations

import numpy as np
import pytest

from gocfdr_des.world.control import Arm, GraspSpec, MoveTo, Pick, Place, run_motion
from gocfdr_des.world.ik import ToolPose
from gocfdr_des.world.world import World


def test_move_to_reaches_the_target_and_reports_its_duration(sorting_world: World) -> None:
    sorting_world.reset()
    arm = Arm(sorting_world, "arm")
    target = ToolPose.at(arm.tcp_pos_m() + np.array([0.1, -0.1, -0.15]), 0.3)
    motion = MoveTo(arm, target=target)
    duration_s = run_motion(sorting_world, motion)
    assert motion.status == "done"
    assert duration_s == pytest.approx(motion.elapsed_s)
    assert 0.5 < duration_s < 2.0
    np.testing.assert_allclose(arm.tcp_pos_m(), target.pos_m, atol=0.005)


def test_stop_holds_the_arm_where_it_is(sorting_world: World) -> None:
    sorting_world.reset()
    arm = Arm(sorting_world, "arm")
    motion = MoveTo(arm, target=ToolPose.at(arm.tcp_pos_m() + np.array([0.0, 0.0, -0.25])))
    for _ in range(30):
        motion.tick()
        sorting_world.step_control()
    motion.stop()
    assert motion.status == "stopped" and motion.tick() is True
    stopped_at = arm.tcp_pos_m()
    sorting_world.run_for(1.0)
    settled = arm.tcp_pos_m()
    np.testing.assert_allclose(settled, stopped_at, atol=0.04)  # servo lag at ~0.3 m/s
    sorting_world.run_for(0.5)
    np.testing.assert_allclose(arm.tcp_pos_m(), settled, atol=1e-3)  # then it holds
    assert motion.elapsed_s == pytest.approx(0.3)


def test_pick_grasps_and_place_releases(sorting_world: World) -> None:
    sorting_world.reset()
    arm = Arm(sorting_world, "arm")
    pick = Pick(arm, obj="red_workpiece", grasp_spec=GraspSpec())
    run_motion(sorting_world, pick)
    assert pick.grasped and arm.held_object == "red_workpiece"
    assert sorting_world.body_pos_m("red_workpiece")[2] > 0.9  # lifted
    target = (0.0, 0.1, 0.775)
    run_motion(sorting_world, Place(arm, obj="red_workpiece", target_pos_m=target))
    sorting_world.run_for(0.3)
    assert arm.held_object is None
    np.testing.assert_allclose(sorting_world.body_pos_m("red_workpiece"), target, atol=0.01)


def test_unknown_robot_and_object_are_clear_errors(sorting_world: World) -> None:
    with pytest.raises(ValueError, match="no robot 'left'"):
        Arm(sorting_world, "left")
    motion = Pick(Arm(sorting_world, "arm"), obj="anvil")
    with pytest.raises(ValueError, match="no body 'anvil'"):
        motion.tick()
