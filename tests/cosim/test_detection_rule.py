"""The co-simulation's task-level detection rule: a drop shows on
the next processed frame (the ``grasped by`` triplet of the carried object disappears), a
misplacement once its place step has completed. Both come from the scene graphs of the
UE pipeline's captures; the verdict comes when the frame has been processed."""

from __future__ import annotations

from dataclasses import replace

import pytest

from gocfdr_des.cosim.episode_draws import episode_draws, framework_plan_for
from gocfdr_des.cosim.simpy_episode import CosimEpisode, EpisodeConfig
from gocfdr_des.scenario import load_scenario

from helpers import PAPER

TASK = PAPER / "cosim_task_level.yaml"


def _episode(fault: str) -> CosimEpisode:
    scenario = load_scenario(TASK, ["replications.count=1", f"cosim.faults=[{fault}]"])
    spec = next(
        p.spec
        for p in scenario.points
        if p.spec.fdr.framework == "goc" and p.spec.fdr.task == "workpiece_sorting"
    )
    draws = episode_draws(spec, 0)
    config = replace(EpisodeConfig.from_spec(spec), horizon_s=60.0)
    return CosimEpisode(config, framework_plan_for(spec, draws.fault_kind), draws)


def _captures(episode: CosimEpisode) -> list[float]:
    """Record the capture times the pipeline asks the physics about."""
    times: list[float] = []
    observe = episode.pipeline.observe

    def spy(capture_s: float) -> list:
        times.append(capture_s)
        return observe(capture_s)

    episode.pipeline.observe = spy
    return times


@pytest.mark.slow
def test_a_drop_is_detected_on_the_next_frame_during_the_place_motion() -> None:
    episode = _episode("object_drop")
    captures = _captures(episode)
    t = episode.run().timeline
    assert t.fault_s is not None and t.visible_s is not None and t.verdict_s is not None
    # the first capture after the drop that the pipeline looked at shows it
    after = [c for c in captures if c >= t.fault_s + episode.config.control_period_s]
    assert t.visible_s == pytest.approx(after[0])
    detection = episode.detection
    assert detection is not None and detection.level == "task"
    assert [x.relation for x in detection.evidence] == ["grasped by"]
    place = episode.runner.plan[detection.step_index]
    assert place.action == "place"  # found while the place motion was still running
    # the verdict is the processed frame's: capture plus the pipeline's stage costs
    assert t.verdict_s > t.visible_s


@pytest.mark.slow
def test_a_misplacement_is_detected_after_its_place_step_completes() -> None:
    episode = _episode("placement_noise")
    t = episode.run().timeline
    assert episode.landed_s is not None and t.visible_s is not None
    assert t.fault_s == episode.landed_s  # the place step's end
    assert t.visible_s >= episode.landed_s
    detection = episode.detection
    assert detection is not None
    assert {x.relation for x in detection.evidence} <= {"inside", "standing on"}
    # the carried object's grasp held the whole way to its release: no drop was seen
    assert episode.alarms.raised == 0
