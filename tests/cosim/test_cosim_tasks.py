"""Co-simulation runs split each point's episodes into pool tasks: every episode is in
exactly one task, the rendered one goes first, and the rows do not depend on the split."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from gocfdr_des.scenario.loader import load_scenario
from gocfdr_des.studies.cosim.kind import EPISODES_PER_TASK, tasks
from gocfdr_des.studies.cosim.point import CosimPayload, simulate_cosim_point

#: results that depend on the numerical environment (make repro-check)
pytestmark = pytest.mark.repro

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def test_tasks_cover_every_episode_once_rendered_first(tmp_path) -> None:
    count = 2 * EPISODES_PER_TASK + 2
    scenario = load_scenario(
        SCENARIOS / "paper/cosim_task_level.yaml", [f"replications.count={count}"]
    )
    found = tasks(scenario, tmp_path)
    assert len(found) == 3 * len(scenario.points)
    assert len({t.key for t in found}) == len(found)
    assert sorted(t.index for t in found) == list(range(len(found)))
    covered: dict[int, list[int]] = {}
    for task in sorted(found, key=lambda t: t.index):
        covered.setdefault(task.payload.index, []).extend(task.payload.replications)
    assert covered == {p.index: list(range(count)) for p in scenario.points}
    rendered = [t for t in found if t.payload.render and t.payload.first == 0]
    assert rendered and found[: len(rendered)] == rendered  # the longest tasks first


def test_rows_are_the_same_however_the_episodes_are_split() -> None:
    scenario = load_scenario(
        SCENARIOS / "paper/cosim_motion_level.yaml",
        ["replications.count=3", "cosim.horizon=60 s"],
    )
    spec = scenario.points[0].spec
    whole = simulate_cosim_point(CosimPayload(0, spec))
    parts = [
        simulate_cosim_point(CosimPayload(0, spec, first=a, stop=b)) for a, b in ((0, 1), (1, 3))
    ]
    pd.testing.assert_frame_equal(pd.concat(parts, ignore_index=True), whole)
