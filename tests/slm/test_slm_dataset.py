"""`gocfdr slm dataset` on one episode: Alpaca rows for every framework, split by scene seed,
deterministic, and a rerun resumes (no episode is run again)."""

from __future__ import annotations

import json

import pytest

from gocfdr_des.perception.scene_graph_2d import RELATIONS_2D
from gocfdr_des.slm.dataset import SPLITS, DatasetConfig, assign_split, build_dataset
from gocfdr_des.slm.representations import SCENE_GRAPH_2D

pytestmark = pytest.mark.slow  # one co-simulated episode


def test_one_episode_dataset_is_deterministic_and_resumes(tmp_path, monkeypatch):
    config = DatasetConfig(episodes_task_level=1, episodes_motion_level=0)
    monkeypatch.setattr("gocfdr_des.slm.dataset.smollm2_tokenizer", lambda: None)
    first = build_dataset(tmp_path / "a", config, tasks=("workpiece_sorting",))
    rows = [
        json.loads(line)
        for s in SPLITS
        for line in (tmp_path / "a" / f"{s}.jsonl").read_text().splitlines()
    ]
    kinds = {"goc", "spatial_constraint", "textual_constraint", SCENE_GRAPH_2D}
    assert {r["framework"] for r in rows} == kinds
    flat = next(r for r in rows if r["framework"] == SCENE_GRAPH_2D)
    graph_lines = flat["instruction"].split("### Scene graph\n")[1].split("\n\n")[0]
    relations = {line.split(", ")[1] for line in graph_lines.splitlines()}
    assert relations and relations <= set(RELATIONS_2D)
    assert all(set(r) >= {"instruction", "input", "output"} for r in rows)
    assert all(r["split"] == assign_split(r, config) for r in rows)
    goc = next(r for r in rows if r["framework"] == "goc")
    assert "### Scene graph" in goc["instruction"] and json.loads(goc["output"])["plan"]
    episode = next((tmp_path / "a" / "episodes").iterdir())
    stamp = episode.stat().st_mtime_ns
    again = build_dataset(tmp_path / "a", config, tasks=("workpiece_sorting",))
    assert episode.stat().st_mtime_ns == stamp and again["rows"] == first["rows"]
    build_dataset(tmp_path / "b", config, tasks=("workpiece_sorting",))
    for s in SPLITS:
        assert (tmp_path / "a" / f"{s}.jsonl").read_bytes() == (
            tmp_path / "b" / f"{s}.jsonl"
        ).read_bytes()
