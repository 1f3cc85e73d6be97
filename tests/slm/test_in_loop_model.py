"""Naming the recovery SLM in a co-simulation scenario: which points run it, what the schema
refuses, what a run checks before its first episode, and the committed run's provenance."""

from __future__ import annotations

import pandas as pd
import pytest

from gocfdr_des.errors import ScenarioError
from gocfdr_des.scenario import load_scenario
from gocfdr_des.slm import registry
from gocfdr_des.studies.preflight import preflight
from gocfdr_des.vocabulary import FINE_TUNED_SLMS, PROPOSED_FRAMEWORK

from helpers import PAPER, REPO

SLM = FINE_TUNED_SLMS[0]
SCENARIO = PAPER / "cosim_task_level_slm.yaml"
TASK_LEVEL = PAPER / "cosim_task_level.yaml"
COMMITTED = REPO / "reports" / "paper" / "cosim_task_level_slm"


def _points(path=TASK_LEVEL, *overrides: str):
    return load_scenario(path, list(overrides)).points


def test_only_goc_points_run_the_named_model() -> None:
    points = _points(TASK_LEVEL, f"cosim.recovery_model={SLM}")
    named = {p.spec.fdr.framework: registry.in_loop_model(p.spec) for p in points}
    assert named.pop(PROPOSED_FRAMEWORK) == SLM
    assert set(named.values()) == {None}  # the baselines plan from their own information


def test_the_edge_cost_stays_the_task_models_card() -> None:
    spec = next(
        p.spec
        for p in _points(SCENARIO)
        if p.spec.cosim.recovery_model == SLM and p.spec.fdr.task == "workpiece_sorting"
    )
    assert spec.fdr.goc.task_model == "llama-3.2-1b-instruct"  # the paper's 1B model
    assert spec.fdr.goc.teacher is None  # a rejected answer runs as it is


def test_a_task_model_naming_the_adapter_still_runs_it() -> None:
    points = _points(TASK_LEVEL, f"fdr.goc.task_model={SLM}")
    assert {registry.in_loop_model(p.spec) for p in points} == {SLM, None}
    assert {registry.in_loop_model(p.spec) for p in _points()} == {None}


@pytest.mark.parametrize(
    ("override", "words"),
    [
        ("cosim.recovery_model=gpt-4o", "'gpt-4o' is no fine-tuned recovery SLM"),
        (
            f"cosim.recovery_model={SLM}",
            "answers task-level recoveries",
        ),
    ],
)
def test_the_schema_refuses_what_cannot_run(override: str, words: str) -> None:
    extra = ["cosim.faults=[external_disturbance]"] if "answers" in words else []
    with pytest.raises(ScenarioError, match=words) as caught:
        load_scenario(TASK_LEVEL, [override, *extra])
    assert "cosim" in str(caught.value)


def test_unset_it_leaves_the_resolved_scenario_as_it_was() -> None:
    spec = _points()[0].spec
    assert "recovery_model" not in spec.model_dump(by_alias=True)["cosim"]


def test_a_run_fails_before_its_first_episode_without_the_engine(monkeypatch) -> None:
    monkeypatch.setenv(registry.ENGINE_ENV, "vllm")
    with pytest.raises(ScenarioError, match="names no in-loop engine"):
        preflight(load_scenario(SCENARIO))


def test_a_run_fails_before_its_first_episode_without_the_adapter(monkeypatch, tmp_path):
    monkeypatch.delenv(registry.ENGINE_ENV, raising=False)
    monkeypatch.setitem(registry.FINE_TUNED, SLM, tmp_path)
    with pytest.raises(ScenarioError, match=r"no adapter_model\.safetensors") as caught:
        registry.check_in_loop(SLM)
    assert caught.value.path == "cosim.recovery_model"


def test_the_committed_run_is_the_models_own() -> None:
    """Every SLM row was answered by the model on an in-loop engine, every call charged as
    the 1B model on the edge; the teacher rows ran no model."""
    episodes = pd.read_csv(COMMITTED / "cosim_episodes.csv")
    stages = pd.read_csv(COMMITTED / "cosim_stages.csv")
    model = episodes[episodes["cosim.recovery_model"] == SLM]
    teacher = episodes[episodes["cosim.recovery_model"].isna()]
    assert len(model) == len(teacher) >= 75
    assert set(model["model_engine"]) <= set(registry.IN_LOOP_ENGINES)
    assert (model["model_calls"] == model["attempts"]).all()
    assert teacher["model_calls"].isna().all()
    assert model["model_teacher_fallbacks"].sum() == 0
    inference = stages[stages["stage"] == "inference"]
    assert set(inference["resource"]) == {"llama-3.2-1b-instruct"}
    assert "teacher_inference" not in set(stages["stage"])
