"""Scenes load and step; the world's timestep contract, state checks, snapshots, rendering."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from gocfdr_des.world import scenes
from gocfdr_des.world.world import (
    TimestepContractError,
    UnstablePhysicsError,
    World,
    substeps_per_control,
)


@pytest.mark.parametrize("name", scenes.SCENE_NAMES)
def test_every_scene_loads_and_steps(name: str) -> None:
    world = World.from_scene(name)
    assert world.n_substeps == 5
    world.run_for(0.5)
    assert math.isclose(world.time_s, 0.5, abs_tol=1e-9)
    for obj in world.layout.objects:  # nothing falls through the table
        assert world.body_pos_m(obj)[2] > 0.74
    assert len(world.robots) == (1 if name == "workpiece_sorting" else 2)


def test_layouts_name_robots_objects_and_fixtures() -> None:
    assert scenes.scene_layout("workpiece_sorting").robots == ("arm",)
    packing = scenes.scene_layout("grocery_packing")
    assert packing.objects == ("milk_carton", "banana", "cup")
    assert "bin" in packing.fixtures
    pallet = scenes.scene_layout("parcel_palletising")
    assert pallet.robots == ("left", "right")
    assert set(pallet.objects) == {"large_parcel", "medium_parcel", "small_parcel"}


def test_arm_comes_from_the_installed_package() -> None:
    model, _ = scenes.build_model("workpiece_sorting")
    assert model.actuator("arm/gripper/fingers_actuator").id >= 0
    assert model.site("arm/gripper/pinch").id >= 0
    assert model.equality("grasp/arm/red_workpiece").id >= 0
    assert model.equality("grasp/human/red_workpiece").id >= 0


def test_unknown_scene_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="Unknown scene 'kitchen'"):
        scenes.scene_path("kitchen")


def test_cli_loads_steps_and_renders(tmp_path, capsys) -> None:
    out = tmp_path / "scene.png"
    assert (
        scenes.main(
            [
                "workpiece_sorting",
                "--seconds",
                "0.1",
                "--render",
                str(out),
                "--width",
                "320",
                "--height",
                "240",
            ]
        )
        == 0
    )
    assert out.stat().st_size > 1000
    assert "workpiece_sorting" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("period_s", "timestep_s", "n"), [(0.01, 0.002, 5), (0.002, 0.002, 1), (0.03, 0.001, 30)]
)
def test_whole_multiples_are_accepted(period_s: float, timestep_s: float, n: int) -> None:
    assert substeps_per_control(period_s, timestep_s) == n


@pytest.mark.parametrize("period_s", [0.003, 0.0101, 0.001, 0.0])
def test_timestep_contract_names_both_values(period_s: float) -> None:
    with pytest.raises(TimestepContractError) as err:
        substeps_per_control(period_s, 0.002)
    assert str(period_s) in str(err.value) and "0.002" in str(err.value)


def test_world_rejects_a_bad_control_period() -> None:
    model, layout = scenes.build_model("workpiece_sorting")
    with pytest.raises(TimestepContractError, match=r"0\.005 s is not a whole multiple"):
        World(model, layout, control_period_s=0.005)


def test_nan_state_raises(sorting_world: World) -> None:
    sorting_world.reset()
    sorting_world.data.qvel[0] = np.nan
    with pytest.raises(UnstablePhysicsError):
        sorting_world.step_control()
    sorting_world.reset()


def test_diverging_state_raises_via_mujoco_warnings(sorting_world: World) -> None:
    sorting_world.reset()
    sorting_world.data.qvel[:] = 1e12  # MuJoCo flags bad qacc/qvel and resets the data
    with pytest.raises(UnstablePhysicsError, match="mjWARN_BAD"):
        sorting_world.step_control()
    sorting_world.reset()
    sorting_world.step_control()  # a clean state steps again


def test_snapshot_restore_replays_the_same_trajectory(sorting_world: World) -> None:
    sorting_world.reset()
    sorting_world.data.ctrl[sorting_world.robots["arm"].arm_actuators[0]] += 0.5
    sorting_world.run_for(0.1)
    snap = sorting_world.snapshot()
    sorting_world.run_for(0.3)
    first = sorting_world.data.qpos.copy()
    sorting_world.restore(snap)
    sorting_world.run_for(0.3)
    np.testing.assert_array_equal(sorting_world.data.qpos, first)


def test_restore_rejects_a_snapshot_of_another_scene(sorting_world: World) -> None:
    other = World.from_scene("grocery_packing")
    with pytest.raises(ValueError, match="another scene"):
        sorting_world.restore(other.snapshot())


def test_render_gives_an_rgb_image(sorting_world: World) -> None:
    sorting_world.reset()
    image = sorting_world.render(width=160, height=120)
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    assert image.std() > 5  # not a blank frame


def test_weld_attach_keeps_the_relative_pose(sorting_world: World) -> None:
    sorting_world.reset()
    weld = sorting_world.weld_id("human", "red_workpiece")
    hand = sorting_world.body_id("human_hand")
    sorting_world.attach(hand, weld)
    before = sorting_world.body_pos_m("red_workpiece") - sorting_world.body_pos_m("human_hand")
    body, hand_pos = sorting_world.human_pose_m()
    sorting_world.set_human_pose(body, hand_pos + np.array([0.0, 0.0, 0.02]))
    sorting_world.run_for(0.2)
    after = sorting_world.body_pos_m("red_workpiece") - sorting_world.body_pos_m("human_hand")
    np.testing.assert_allclose(after, before, atol=2e-3)
    sorting_world.detach(weld)
    assert sorting_world.active_welds() == []
    mujoco.mj_resetData(sorting_world.model, sorting_world.data)
    sorting_world.reset()


def test_built_models_are_copies_of_one_compile_that_step_like_a_fresh_compile() -> None:
    first, _ = scenes.build_model("grocery_packing")
    second, _ = scenes.build_model("grocery_packing")
    assert first is not second
    first.eq_data[:] += 1.0  # an episode's welds stay in its own model
    assert not np.array_equal(first.eq_data, second.eq_data)
    fresh = scenes.build_spec("grocery_packing")[0].compile()
    states = []
    for model in (second, fresh):
        world = World(model, scenes.scene_layout("grocery_packing"))
        robot = next(iter(world.robots.values()))
        world.data.ctrl[robot.arm_actuators[:2]] += 0.5
        world.run_for(0.5)
        states.append(world.snapshot().state)
    np.testing.assert_array_equal(states[0], states[1])  # bit for bit
