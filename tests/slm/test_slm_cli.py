"""`gocfdr slm dataset | train | distill | eval | card` refuse what cannot work with exit 2 and
one line, before any co-simulated episode runs or any model loads: episode counts below one,
a dataset whose split came out empty, a data folder without the split a command reads,
settings out of range, adapter labels and folders that cannot be, and missing files."""

from __future__ import annotations

import json
import re

import pytest

from gocfdr_des.cli import main
from gocfdr_des.slm.dataset import DatasetConfig, split_of


def _one_line_error(capsys, after_bar: bool = False) -> str:
    """The error printed, checked to be one line (``after_bar``: after a progress bar)."""
    err = capsys.readouterr().err
    assert "Traceback" not in err
    if after_bar:
        err = err.rsplit("\r", 1)[-1].split("\n", 1)[-1]
    assert err.startswith("gocfdr: error: ") and err.count("\n") == 1, err
    return err


@pytest.fixture
def no_model(monkeypatch):
    """Loading the student or running an episode fails the test: every refusal comes first."""

    def refuse(*args, **kwargs):
        raise AssertionError("a model was loaded or an episode run before the input check")

    monkeypatch.setattr("gocfdr_des.slm.student.load_base", refuse)
    monkeypatch.setattr("gocfdr_des.slm.dataset.episode_rows", refuse)
    monkeypatch.setattr("gocfdr_des.slm.evaluate.evaluate", refuse)


@pytest.mark.parametrize(
    ("flag", "value"),
    [("--episodes-task-level", "0"), ("--episodes-motion-level", "-1")],
)
def test_dataset_refuses_episode_counts_below_one(flag, value, tmp_path, capsys, no_model):
    assert main(["slm", "dataset", "--out", str(tmp_path / "d"), flag, value]) == 2
    err = _one_line_error(capsys)
    assert flag in err and value in err and "at least 1" in err
    assert not (tmp_path / "d").exists()


def _seeds_in(split: str, count: int) -> list[int]:
    """The first ``count`` scene seeds the default split puts in ``split``."""
    config = DatasetConfig()
    return [s for s in range(1000) if split_of(s, config) == split][:count]


def test_dataset_with_an_empty_split_exits_2_naming_it(tmp_path, capsys, monkeypatch, no_model):
    """One scene a task leaves splits empty: the command says which, with the scene count
    per split and the option to raise, before any episode is co-simulated (the splits
    follow from the episodes' draws alone)."""

    def no_episode(*args, **kwargs):
        raise AssertionError("an episode ran before the splits were checked")

    monkeypatch.setattr("gocfdr_des.slm.dataset.episode_rows", no_episode)
    out = tmp_path / "d"
    argv = ["slm", "dataset", "--out", str(out)]
    argv += ["--episodes-task-level", "1", "--episodes-motion-level", "1"]
    assert main(argv) == 2
    err = _one_line_error(capsys)
    assert "split" in err and "empty" in err and "raise --episodes-task-level" in err
    counts = re.search(r"(\d+) scene\(s\) fell (\d+) train / (\d+) val / (\d+) test", err)
    assert counts is not None
    total, *per_split = (int(g) for g in counts.groups())
    assert sum(per_split) == total and 0 in per_split
    assert not out.exists()  # refused before the folder was made


def _data(tmp_path, **splits: int):
    """A dataset folder with ``n`` GoC task-level rows in each named split file."""
    data = tmp_path / "data"
    data.mkdir()
    row = {"instruction": "p", "input": "", "output": "{}", "framework": "goc", "level": "task"}
    for split, rows in splits.items():
        (data / f"{split}.jsonl").write_text((json.dumps(row) + "\n") * rows)
    return data


@pytest.mark.parametrize(
    ("splits", "words"),
    [
        ({}, ["train.jsonl is missing", "gocfdr slm dataset"]),
        ({"train": 0, "val": 2}, ["train.jsonl has no goc task-level rows", "empty"]),
        ({"train": 3}, ["val.jsonl is missing"]),
        ({"train": 3, "val": 0}, ["val.jsonl has no goc task-level rows"]),
    ],
    ids=["no_train", "empty_train", "no_val", "empty_val"],
)
def test_train_refuses_a_missing_or_empty_split_before_the_model(
    splits, words, tmp_path, capsys, no_model
):
    data = _data(tmp_path, **splits)
    assert main(["slm", "train", "--data", str(data), "--out", str(tmp_path / "run")]) == 2
    err = _one_line_error(capsys)
    assert "--data" in err and all(word in err for word in words), err


def test_train_refuses_a_file_that_is_not_a_split(tmp_path, capsys, no_model):
    data = _data(tmp_path, val=1)
    (data / "train.jsonl").write_text("not json\n")
    assert main(["slm", "train", "--data", str(data), "--out", str(tmp_path / "run")]) == 2
    error = _one_line_error(capsys)
    assert "train.jsonl: line 1" in error and "not valid JSON" in error
    assert "gocfdr slm dataset" in error


@pytest.mark.parametrize(
    ("flag", "value"),
    [("--steps", "0"), ("--lr", "0"), ("--rank", "-2"), ("--batch-size", "0")],
)
def test_train_refuses_bad_settings_before_the_model(flag, value, tmp_path, capsys, no_model):
    data = _data(tmp_path, train=2, val=1)
    argv = ["slm", "train", "--data", str(data), "--out", str(tmp_path / "run"), flag, value]
    assert main(argv) == 2
    assert flag in _one_line_error(capsys)


def test_eval_refuses_a_missing_test_split_and_unknown_variants(tmp_path, capsys, no_model):
    data = _data(tmp_path, train=2, val=1)
    out = str(tmp_path / "eval")
    assert main(["slm", "eval", "--data", str(data), "--out", out]) == 2
    assert "test.jsonl is missing" in _one_line_error(capsys)
    argv = ["slm", "eval", "--data", str(data), "--out", out, "--variants", "lora,gpt"]
    assert main(argv) == 2
    assert "--variants" in _one_line_error(capsys)


@pytest.mark.parametrize(("flag", "value"), [("--weight-decay", "-1"), ("--lora-dropout", "1")])
def test_train_refuses_table_i_settings_out_of_range(flag, value, tmp_path, capsys, no_model):
    data = _data(tmp_path, train=2, val=1)
    argv = ["slm", "train", "--data", str(data), "--out", str(tmp_path / "run"), flag, value]
    assert main(argv) == 2
    err = _one_line_error(capsys)
    assert flag in err and "between" in err


def test_eval_refuses_a_bad_adapter_label_before_the_model(tmp_path, capsys, no_model):
    data = _data(tmp_path, train=2, val=1)
    out = str(tmp_path / "eval")
    for value, words in (
        ("teacher=models/slm", "neither 'base' nor 'teacher'"),
        ("Big Label=models/slm", "lower-case letters"),
        (f"a={tmp_path / 'nowhere'}", "is not a folder"),
    ):
        assert main(["slm", "eval", "--data", str(data), "--out", out, "--adapter", value]) == 2
        err = _one_line_error(capsys)
        assert "--adapter" in err and words in err


@pytest.mark.parametrize(("flag", "value"), [("--rounds", "0"), ("--scenes-per-round", "0")])
def test_distill_refuses_bad_settings_before_any_episode(flag, value, tmp_path, capsys, no_model):
    argv = ["slm", "distill", "--data", str(tmp_path), "--adapter", "models/slm"]
    assert main([*argv, "--out", str(tmp_path / "run"), flag, value]) == 2
    assert flag in _one_line_error(capsys)
    assert main([*argv, "--out", str(tmp_path / "run")]) == 2  # no manifest in --data
    err = _one_line_error(capsys)
    assert "--data" in err and "manifest.json" in err
    assert not (tmp_path / "run").exists()


def test_card_names_the_files_it_lacks(tmp_path, capsys):
    assert main(["slm", "card", "--adapter", str(tmp_path)]) == 2
    err = _one_line_error(capsys)
    assert "--adapter" in err and "distill_log.json" in err and "finetuned/summary.json" in err


def test_a_representation_reads_its_own_rows_only(tmp_path, capsys, no_model):
    """GoC rows alone hold no keypoint rows: train and eval of that representation say so
    (naming the row kind), before the model."""
    data = _data(tmp_path, train=2, val=1, test=1)
    run = ["--out", str(tmp_path / "run"), "--representation", "keypoints"]
    assert main(["slm", "train", "--data", str(data), *run]) == 2
    assert "has no spatial_constraint task-level rows" in _one_line_error(capsys)
    assert main(["slm", "eval", "--data", str(data), *run]) == 2
    assert "has no spatial_constraint task-level rows" in _one_line_error(capsys)
    argv = ["slm", "representations", "--data", str(data), "--out", str(tmp_path / "s")]
    assert main([*argv, "--only", "3d_sg,depth"]) == 2
    assert "--only" in (err := _one_line_error(capsys)) and "'depth'" in err
    assert main([*argv, "--only", "textual"]) == 2
    assert "has no textual_constraint task-level rows" in _one_line_error(capsys)
    assert not (tmp_path / "s").exists()


def test_eval_on_llama_cpp_without_it_says_how_to_install(tmp_path, capsys, no_model, monkeypatch):
    monkeypatch.setattr("gocfdr_des.slm.llama_engine.llama_available", lambda: False)
    data = _data(tmp_path, train=2, val=1, test=1)
    argv = ["slm", "eval", "--data", str(data), "--out", str(tmp_path / "e")]
    assert main([*argv, "--engine", "llama-cpp"]) == 2
    err = _one_line_error(capsys)
    assert "--engine" in err and "make setup-llama" in err
