"""The recovery dataset's train / validation / test split: by scene, in the stated fractions,
every split filled, and every row written to exactly the file of its split."""

from __future__ import annotations

import json
import math
from collections import Counter

import pytest

from gocfdr_des.cosim.episode_draws import episode_draws
from gocfdr_des.rng import stream
from gocfdr_des.slm.dataset import (
    SCENE_SPLITS,
    SPLITS,
    DatasetConfig,
    build_dataset,
    point_spec,
    scene_templates,
    split_of,
)
from gocfdr_des.slm.instructions import HELD_OUT, TEMPLATES

SEEDS = 4000
"""Scene seeds drawn for the fraction check: a split's count then has a binomial standard
deviation of at most 32 scenes."""


def _shares(config: DatasetConfig) -> dict[str, float]:
    """The probability of each split stated by the config: test and val fractions, train the
    rest."""
    return {
        "train": 1.0 - config.val_fraction - config.test_fraction,
        "val": config.val_fraction,
        "test": config.test_fraction,
    }


def _within_binomial(counts: Counter, shares: dict[str, float], n: int, sigmas: float) -> None:
    for split, p in shares.items():
        mean, sd = n * p, math.sqrt(n * p * (1.0 - p))
        assert abs(counts[split] - mean) <= sigmas * sd, (split, dict(counts), round(mean, 1))


def _default_scene_seeds(config: DatasetConfig) -> list[int]:
    """The scene (initial-state) seeds of the default dataset's task-level replications."""
    spec = point_spec("task", "workpiece_sorting")
    return [episode_draws(spec, r).seed for r in range(config.episodes_task_level)]


@pytest.mark.parametrize(
    "config",
    [DatasetConfig(), DatasetConfig(val_fraction=0.3, test_fraction=0.1)],
    ids=["default", "val_larger_than_test"],
)
def test_split_fractions_give_splits_of_the_stated_sizes(config):
    """A scene falls in test with probability ``test_fraction``, in val with ``val_fraction``
    and in train otherwise, so over many scene seeds each split's count lies within 4.5
    binomial standard deviations of fraction x scenes (and no split is empty)."""
    seeds = stream(0, "test", "slm", "scene_seeds").integers(2**31, size=SEEDS)
    counts = Counter(split_of(int(s), config) for s in seeds)
    assert set(counts) == set(SCENE_SPLITS)
    _within_binomial(counts, _shares(config), SEEDS, sigmas=4.5)


def test_the_default_dataset_fills_every_split():
    """The default dataset's scenes (its 40 task-level replications; the motion-level ones are
    the first of the same scenes) give a non-empty train, val and test split, each within 3
    binomial standard deviations of its stated share."""
    config = DatasetConfig()
    seeds = _default_scene_seeds(config)
    assert len(set(seeds)) == len(seeds)  # one scene per replication
    counts = Counter(split_of(s, config) for s in seeds)
    assert all(counts[s] > 0 for s in SCENE_SPLITS), dict(counts)
    _within_binomial(counts, _shares(config), len(seeds), sigmas=3.0)


def test_every_row_is_written_to_exactly_its_split(tmp_path, monkeypatch):
    """The split files are disjoint and together hold every row of every episode, each in the
    split of its scene seed; the manifest counts them. (The episodes are written beforehand,
    so the build only splits them.)"""
    config = DatasetConfig(episodes_task_level=40, episodes_motion_level=0)
    monkeypatch.setattr("gocfdr_des.slm.dataset.smollm2_tokenizer", lambda: None)
    episodes = tmp_path / "episodes"
    episodes.mkdir()
    expected: dict[str, str] = {}
    for rep, seed in enumerate(_default_scene_seeds(config)):
        rows = [
            {
                "id": f"{rep}/{k}/{template}",
                "scene_seed": seed,
                "task": "workpiece_sorting",
                "template": template,
                "framework": "goc",
                "level": "task",
                "instruction": f"prompt {rep} {k} {template}",
                "input": "",
                "output": "{}",
            }
            for k in range(2)
            for template in range(len(TEMPLATES["workpiece_sorting"]))
        ]
        seen, unseen = scene_templates(seed, config)
        scene_split = split_of(seed, config)
        for r in rows:
            if r["template"] == seen:
                expected[r["id"]] = scene_split
            elif r["template"] == unseen and scene_split == "test":
                expected[r["id"]] = "test_unseen"
        summary = {"scene_seed": seed, "replication": rep, "rows": len(rows)}
        (episodes / f"task_workpiece_sorting_{rep:03d}.json").write_text(
            json.dumps({"summary": summary, "rows": rows})
        )
    manifest = build_dataset(tmp_path, config, tasks=("workpiece_sorting",))
    written = {
        s: [json.loads(line)["id"] for line in (tmp_path / f"{s}.jsonl").read_text().splitlines()]
        for s in SPLITS
    }
    ids = [i for s in SPLITS for i in written[s]]
    assert sorted(ids) == sorted(expected)  # every row once: disjoint and covering
    assert all(expected[i] == s for s in SPLITS for i in written[s])
    assert all(written[s] for s in SPLITS)
    assert manifest["rows"] == {s: len(written[s]) for s in SPLITS}


def test_the_unseen_split_holds_only_held_out_wordings_of_test_scenes(tmp_path, monkeypatch):
    """Built from the same fake episodes: train and val rows use training templates only,
    and test_unseen rows are the test scenes' held-out wordings (the overlap says so)."""
    test_every_row_is_written_to_exactly_its_split(tmp_path, monkeypatch)
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    rows = {
        s: [json.loads(line) for line in (tmp_path / f"{s}.jsonl").read_text().splitlines()]
        for s in SPLITS
    }
    assert all(r["template"] not in HELD_OUT for s in ("train", "val", "test") for r in rows[s])
    assert all(r["template"] in HELD_OUT for r in rows["test_unseen"])
    test_scenes = {r["scene_seed"] for r in rows["test"]}
    assert {r["scene_seed"] for r in rows["test_unseen"]} == test_scenes
    overlap = manifest["overlap"]
    assert overlap["test_unseen"]["shared_template"] == 0
    assert overlap["test"]["shared_scene"] == overlap["test_unseen"]["shared_scene"] == 0
    assert overlap["test"]["rows"] == len(rows["test"]) == len(rows["test_unseen"])


def test_template_zero_is_the_scenario_description():
    """The prompt of template 0 is the scenario's own prompt: its wording is the task's
    description in scenarios/paper/fdr/tasks.yaml, character for character."""
    for task, wordings in TEMPLATES.items():
        spec = point_spec("task", task)
        assert wordings[0] == spec.fdr.task_config.description
        assert len(set(wordings)) == len(wordings) == len(TEMPLATES["workpiece_sorting"])
