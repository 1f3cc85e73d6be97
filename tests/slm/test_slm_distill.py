"""Online distillation (paper Sec. IV-E): the student acts on fresh train scenes, each failure
goes to the teacher with the failed answer, the corrections train the student; rounds are
logged and a rerun resumes. The teacher interface takes an LLM behind a text callable."""

from __future__ import annotations

import json
from dataclasses import asdict

import pytest
from test_slm_model import tiny  # noqa: F401 (the tiny random Llama fixture)

from gocfdr_des.slm.dataset import DatasetConfig, split_of
from gocfdr_des.slm.teacher import (
    Correction,
    Failure,
    PromptedTeacher,
    SymbolicTeacher,
    correction_prompt,
)

ROW = {"instruction": "### Task\nsort\n### Scene graph\n(a, on, b)", "output": '{"plan":[]}'}


def test_the_symbolic_teacher_corrects_with_the_state_s_command_and_a_reason():
    failure = Failure(ROW, "{oops", "format", "does not parse: no JSON object in the output")
    fix = SymbolicTeacher().correct(failure)
    assert fix.command == ROW["output"]
    assert "required format" in fix.reason and "does not parse" in fix.reason
    twin = SymbolicTeacher().correct(Failure(ROW, "{}", "twin", "cup out of left's reach"))
    assert "digital twin refuses" in twin.reason and "cup out of left's reach" in twin.reason


def test_an_llm_teacher_gets_observation_task_and_failed_answer():
    seen = []

    def complete(prompt: str) -> str:
        seen.append(prompt)
        return json.dumps({"command": {"plan": [{"robot": "r"}]}, "reason": "wrong arm"})

    failure = Failure(ROW, "the failed answer", "no_progress", "task check failed")
    fix = PromptedTeacher(complete).correct(failure)
    assert fix == Correction('{"plan":[{"robot":"r"}]}', "wrong arm")
    (prompt,) = seen
    assert prompt == correction_prompt(failure)
    assert ROW["instruction"] in prompt and "the failed answer" in prompt
    assert "no task progress" in prompt
    with pytest.raises(ValueError, match="not"):
        PromptedTeacher(lambda _: "[]").correct(failure)


@pytest.mark.slow  # two co-simulated episodes, each judged in physics
def test_a_round_corrects_every_failure_and_a_rerun_resumes(tmp_path, tiny):  # noqa: F811
    pytest.importorskip("peft")
    pytest.importorskip("ctranslate2")
    from gocfdr_des.slm.distill import FIRST_REPLICATION, DistillConfig, distill
    from gocfdr_des.slm.train import TrainConfig, lora_model

    data = tmp_path / "data"
    data.mkdir()
    (data / "manifest.json").write_text(json.dumps({"config": asdict(DatasetConfig())}))
    model, tok = tiny
    config = TrainConfig(checkpoint_every=1)
    student = (lora_model(model, config), tok)
    distill_config = DistillConfig(rounds=1, scenes_per_round=2, epochs=1, constrained=False)
    log = distill(data, tmp_path, tmp_path / "run", distill_config, config, student=student)
    (entry,) = log["rounds"]
    # a random 1M-parameter model writes no command: both answers fail on format
    assert entry["scenes"] == 2 and entry["student_success"] == 0
    assert entry["failures"]["format"] == 2 and entry["corrections"] == 2
    assert entry["trained_on"] == 2 and entry["steps"] == 2
    corrections = [
        json.loads(line)
        for line in (tmp_path / "run" / "round_1" / "corrections.jsonl").read_text().splitlines()
    ]
    assert all(c["failure"] == "format" and c["teacher_reason"] for c in corrections)
    assert all(split_of(c["scene_seed"], DatasetConfig()) == "train" for c in corrections)
    assert all(c["replication"] >= FIRST_REPLICATION for c in corrections)
    assert (tmp_path / "run" / "adapter" / "adapter_config.json").is_file()
    again = distill(data, tmp_path, tmp_path / "run", distill_config, config, student=student)
    assert again["rounds"] == log["rounds"]  # resumed: no round ran again
