"""`gocfdr slm representations`: one student per representation, trained and evaluated on
that representation's rows only, resumed without retraining, tabled against the 3D-SG."""

from __future__ import annotations

import dataclasses
import json

import pytest

from gocfdr_des.slm.representation_study import StudyConfig, run_study
from gocfdr_des.slm.representations import REPRESENTATIONS

SUCCESS = {"3d_sg": 60, "keypoints": 45, "textual": 20, "2d_sg": 30}


def _count(k: int, n: int) -> dict:
    return {"k": k, "rate": k / n, "wilson95": [max(0.0, k / n - 0.1), min(1.0, k / n + 0.1)]}


def test_each_student_sees_only_its_rows_and_a_rerun_trains_nothing(tmp_path, monkeypatch):
    trained, evaluated = [], []

    def fake_train(data, out, config):
        trained.append(config.framework)
        summary = {"steps": config.steps, "train_rows": 10, "last_loss_mean10": 0.1}
        out.mkdir(parents=True, exist_ok=True)
        (out / "summary.json").write_text(json.dumps(summary))
        return summary

    def fake_evaluate(data, adapters, out, config):
        (label,) = adapters
        evaluated.append((label, config.framework, config.variants, config.split))
        n = config.prompts
        counts = {key: _count(SUCCESS[label], n) for key in ("schema_valid", "twin_ok", "agree")}
        results = {
            f"{label}+constrained": {"n": n, **counts, "success": _count(SUCCESS[label], n)},
            "teacher": {"n": n, "success": _count(86, n)},
        }
        out.mkdir(parents=True, exist_ok=True)
        config_json = json.loads(json.dumps(dataclasses.asdict(config)))
        (out / "results.json").write_text(json.dumps({"config": config_json, "results": results}))
        answer = {"variant": f"{label}+constrained", "text": '{"plan":[]}'}
        (out / "answers.jsonl").write_text(json.dumps(answer) + "\n")

    monkeypatch.setattr("gocfdr_des.slm.train.train", fake_train)
    monkeypatch.setattr("gocfdr_des.slm.evaluate.evaluate", fake_evaluate)
    config = StudyConfig(steps=7, prompts=100)
    summary = run_study(tmp_path / "data", tmp_path / "study", config)

    assert trained == [r.rows for r in REPRESENTATIONS.values()]
    assert [e[:2] for e in evaluated] == [(n, r.rows) for n, r in REPRESENTATIONS.items()]
    assert all(e[2] == (f"{e[0]}+constrained",) and e[3] == "test_unseen" for e in evaluated)
    entries = summary["representations"]
    assert {n: e["success"]["k"] for n, e in entries.items()} == SUCCESS
    against = {c["challenger"]: c for c in summary["against_3d_sg"]}
    assert set(against) == {"keypoints", "textual", "2d_sg"}
    assert against["textual"]["difference"] == pytest.approx(-0.40)
    assert against["textual"]["fisher_p_two_sided"] < against["keypoints"]["fisher_p_two_sided"]
    table = (tmp_path / "study" / "REPRESENTATIONS.md").read_text()
    assert "| 2d_sg |" in table and "86/100" in table

    assert all(e["empty_plans"] == 1 for e in entries.values())

    trained.clear()
    evaluated.clear()
    run_study(tmp_path / "data", tmp_path / "study", config)
    assert trained == [] and evaluated == []  # every run already done with these settings
    run_study(tmp_path / "data", tmp_path / "study", StudyConfig(steps=8, prompts=100))
    assert len(trained) == len(REPRESENTATIONS)  # a longer budget trains again (resumes)
