"""The factory co-simulation: cells on one clock share the network and the edge.

Checked: the layout's geometry (closed form), a factory of one cell being the single-cell
episode exactly (same process: the coupling adds nothing by itself), cells drawing their
own robots' states and faults, and contention (more cells on one narrow uplink make the
baselines' uplinked checks slower, with a wide margin)."""

from __future__ import annotations

import math

import pytest

from gocfdr_des.cosim.episode_draws import episode_draws, framework_plan_for
from gocfdr_des.cosim.factory import FactoryEpisode, cell_distances_m, cell_positions_m
from gocfdr_des.cosim.simpy_episode import CosimEpisode, EpisodeConfig
from gocfdr_des.errors import ScenarioError
from gocfdr_des.scenario.cosim_schema import FactoryConfig
from gocfdr_des.scenario.loader import load_scenario

from helpers import REPO

SCENARIO = REPO / "scenarios/paper/factory_capacity.yaml"


def _spec(*overrides: str):
    return load_scenario(SCENARIO, list(overrides)).spec


def test_cells_fill_the_grid_nearest_first_and_keep_their_places() -> None:
    positions = cell_positions_m(16, 10.0)
    assert positions[:4] == cell_positions_m(4, 10.0)  # a larger factory adds cells
    assert len(set(positions)) == 16
    radii = [math.hypot(*p) for p in positions]
    assert radii == sorted(radii)
    assert radii[0] == pytest.approx(5 * math.sqrt(2))  # a grid centre next to the AP
    far = FactoryConfig(cells=16, spacing=10.0, height_difference=6.5)
    assert cell_distances_m(far)[0] == pytest.approx(math.sqrt(50 + 6.5**2))


def test_a_factory_of_one_cell_is_the_single_cell_episode() -> None:
    distance = f"{math.hypot(5, 5, 6.5)} m"
    links = [f"channel.uplink.distance={distance}", f"channel.downlink.distance={distance}"]
    base = ["fdr.framework=spatial_constraint", "fdr.task=workpiece_sorting", *links]
    spec = _spec(*base, "cosim.factory.cells=1")
    (in_factory,) = FactoryEpisode(spec, 0).run()
    alone_spec = _spec(*base, "cosim.factory=null")
    draws = episode_draws(alone_spec, 0)
    plan = framework_plan_for(alone_spec, str(draws.fault_kind))
    alone = CosimEpisode(EpisodeConfig.from_spec(alone_spec), plan, draws).run()
    assert (in_factory.success, in_factory.reasons) == (alone.success, alone.reasons)
    assert in_factory.timeline.fdr_s == alone.timeline.fdr_s
    assert in_factory.sim_time_s == alone.sim_time_s
    assert in_factory.frames_processed == alone.frames_processed


def test_every_cell_draws_its_own_robot_and_fault() -> None:
    spec = _spec("cosim.factory.cells=6")
    factory = FactoryEpisode(spec, 0)
    seeds = {c.episode.draws.seed for c in factory.cells}
    times = {c.episode.draws.fault_time_s for c in factory.cells}
    assert len(seeds) == 6 and len(times) == 6
    assert [c.task for c in factory.cells[:3]] == [
        "workpiece_sorting",
        "grocery_packing",
        "parcel_palletising",
    ]
    assert [c.episode.ue for c in factory.cells] == list(range(6))


def test_cells_on_one_narrow_uplink_wait_for_each_other() -> None:
    """The textual baseline uplinks a JPEG per check: eight cells on one 1 MHz uplink
    process fewer frames per cell-second than one cell alone (each upload waits its turn;
    measured 0.57 of the lone cell's rate, asserted below 0.75)."""
    fixed = [
        "fdr.framework=textual_constraint",
        "cosim.horizon=25 s",
        "cosim.text_description.perception=truth",  # the networks add nothing to this check
    ]
    (one,) = FactoryEpisode(_spec(*fixed, "cosim.factory.cells=1"), 0).run()
    eight = FactoryEpisode(_spec(*fixed, "cosim.factory.cells=8"), 0).run()
    rate_one = one.frames_processed / one.sim_time_s
    rate_eight = sum(r.frames_processed for r in eight) / sum(r.sim_time_s for r in eight)
    assert rate_eight < 0.75 * rate_one


def test_an_unknown_cell_task_is_refused_with_its_path() -> None:
    with pytest.raises(ScenarioError, match=r"cosim\.factory\.tasks"):
        _spec("cosim.factory.tasks=[welding]")


def test_a_cell_task_without_its_fdr_entry_is_refused_at_load() -> None:
    from pydantic import ValidationError

    from gocfdr_des.scenario.schema import ScenarioSpec

    data = _spec().model_dump(mode="json", by_alias=True)
    del data["fdr"]["tasks"]["parcel_palletising"]
    with pytest.raises(ValidationError, match=r"cosim\.factory\.tasks \['parcel_palletising'\]"):
        ScenarioSpec.model_validate(data)
