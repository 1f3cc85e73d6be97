"""Every command that writes a folder keeps ``gocfdr run``'s promise about the user's files.

For each command the expensive work (rendering, training, co-simulated episodes, model
loading) is a stub that writes a few files and records that it ran, so each case checks
only the folder rules: a non-empty folder of something else is refused without
``--force`` (exit 2, one line, nothing changed, nothing added, no lock), ``--force`` writes
only the command's own files and lists them in ``gocfdr-output.json``, a rerun into the
command's own folder needs no ``--force``, and a path under a file or a folder that cannot
be written is refused before the work starts. The single-file outputs (``perception
evaluate``, ``profile --table``), ``claims``, ``run``, ``batch`` and the torch caches of
the torch commands follow.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from gocfdr_des.cli import main
from gocfdr_des.errors import ScenarioError
from gocfdr_des.results.command_folder import MARKER_JSON

from helpers import PAPER, REPO, SCENARIOS

FADING = SCENARIOS / "examples" / "fading_sweep.yaml"
RUN_FAST = [
    "--quiet",
    "--executor",
    "serial",
    "--set=replications.count=2",
    "--set=sweep.grid.channel.uplink.bandwidth=[5 MHz, 50 MHz]",
]
USER_FILES = {"notes.txt": b"my notes\n", "sub/data.bin": b"\x00my data\xff"}


@dataclass(frozen=True)
class Command:
    """A folder-writing command: its arguments, its expensive function and what it writes."""

    name: str
    argv: Callable[[Path, Path], list[str]]  # (out, a folder for its inputs) -> argv
    stub: str  # the expensive function, replaced by the stub
    result: Any  # what the stub returns to the command
    writes: tuple[str, ...]  # the files the stub writes into the output folder


def _file(path: Path, text: str = "{}") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path.parent


def _slm_data(inputs: Path) -> Path:
    row = {"instruction": "p", "input": "", "output": "{}", "framework": "goc", "level": "task"}
    return _file(inputs / "slm_data" / "test.jsonl", json.dumps(row) + "\n")


COMMANDS = [
    Command(
        "profile",
        lambda out, inputs: ["profile", "--out", str(out)],
        "gocfdr_des.perception.profiler.run_profile",
        "measured",
        ("profile.yaml", "stage_samples/segmentation.csv"),
    ),
    Command(
        "profile --from",
        lambda out, inputs: [
            "profile",
            "--from",
            str(_file(inputs / "measured" / "flops.json")),
            "--card",
            "rtx-2060",
            "--out",
            str(out),
        ],
        "gocfdr_des.perception.projection.project_profile",
        {"stages": {}},
        ("profile.yaml", "projection.json"),
    ),
    Command(
        "perception dataset",
        lambda out, inputs: ["perception", "dataset", "--quiet", "--out", str(out)],
        "gocfdr_des.perception.dataset.build_dataset",
        {"counts": {"frames": 1}},
        ("manifest.json", "frames/00000_00.npz"),
    ),
    Command(
        "perception train",
        lambda out, inputs: [
            "perception",
            "train",
            "--data",
            str(_file(inputs / "data" / "manifest.json")),
            "--out",
            str(out),
        ],
        "gocfdr_des.perception.train.train",
        {"nets": {}},
        ("segnet.pt", "seg/checkpoint.pt"),
    ),
    Command(
        "perception publish",
        lambda out, inputs: [
            "perception",
            "publish",
            "--run",
            str(_file(inputs / "run" / "segnet.pt")),
            "--data",
            str(_file(inputs / "data" / "manifest.json")),
            "--out",
            str(out),
        ],
        "gocfdr_des.perception.publish.publish",
        {"accuracy": {"segmentation": {"mask_iou_mean": 0.5}}, "flops": {}},
        ("segnet.pt", "heldout/manifest.json"),
    ),
    Command(
        "slm dataset",
        lambda out, inputs: ["slm", "dataset", "--out", str(out)],
        "gocfdr_des.slm.dataset.build_dataset",
        {
            "rows": {"train": 2, "val": 1, "test": 1, "test_unseen": 1},
            "episodes": [],
            "overlap": {
                "framework": "goc",
                "level": "task",
                "train": {"rows": 2, "distinct_prompts": 2, "distinct_answers": 1},
            },
        },
        ("manifest.json", "episodes/task_a_000.json"),
    ),
    Command(
        "slm train",
        lambda out, inputs: ["slm", "train", "--data", str(_slm_data(inputs)), "--out", str(out)],
        "gocfdr_des.slm.train.train",
        {"steps": 1},
        ("summary.json", "adapter/adapter_config.json"),
    ),
    Command(
        "slm eval",
        lambda out, inputs: [
            "slm",
            "eval",
            "--data",
            str(_slm_data(inputs)),
            "--adapter",
            "none",
            "--out",
            str(out),
        ],
        "gocfdr_des.slm.evaluate.evaluate",
        "report",
        ("results.json", "report.md"),
    ),
    Command(
        "cosim export-motions",
        lambda out, inputs: [
            "cosim",
            "export-motions",
            str(inputs / "cosim_run"),
            "--out",
            str(out),
        ],
        "gocfdr_des.studies.cosim.motions.export_motions",
        "index.csv",
        ("index.csv", "grocery_packing__object_drop__goc.csv"),
    ),
]
IDS = [c.name.replace(" ", "_") for c in COMMANDS]


class Work:
    """The stub of a command's expensive function: writes the command's files into the
    output folder it is given, and records each call."""

    def __init__(self, command: Command, out: Path) -> None:
        self.command, self.out, self.calls = command, out, 0

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        self.calls += 1
        given = [Path(a) for a in (*args, *kwargs.values()) if isinstance(a, str | Path)]
        assert self.out in given, f"the command did not pass its --out folder: {given}"
        for rel in self.command.writes:
            _file(self.out / rel, f"written by {self.command.name}\n")
        return self.command.result


def _stub(monkeypatch, command: Command, out: Path) -> Work:
    work = Work(command, out)
    monkeypatch.setattr(command.stub, work)
    return work


def _tree(root: Path) -> dict[str, bytes | None]:
    """Every file (its bytes) and folder (None) under ``root``, hidden ones included."""
    found: dict[str, bytes | None] = {}
    for dirpath, dirs, names in os.walk(root):
        for name in dirs:
            found[os.path.relpath(os.path.join(dirpath, name), root)] = None
        for name in names:
            path = Path(dirpath) / name
            found[str(path.relative_to(root))] = path.read_bytes()
    return found


def _user_folder(out: Path, extra: tuple[str, ...] = ()) -> None:
    for rel, data in USER_FILES.items():
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        (out / rel).write_bytes(data)
    for rel in extra:  # a file of the user's with the name of one the command writes
        _file(out / rel, "the user's own\n")


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.startswith("gocfdr: error: ") and err.count("\n") == 1, err
    return err


def _marker(out: Path) -> dict[str, Any]:
    return json.loads((out / MARKER_JSON).read_text())


def _no_residue(root: Path) -> None:
    """No lock file and no temporary file anywhere under ``root``."""
    left = [p for p in _tree(root) if p.endswith((".gocfdr.lock", ".tmp"))]
    assert left == [], left


@pytest.fixture
def unwritable(tmp_path, monkeypatch):
    """A folder this user cannot write into (root writes anywhere: access is denied to it)."""
    folder = tmp_path / "read_only"
    folder.mkdir()
    folder.chmod(0o555)
    if os.geteuid() == 0:
        real = os.access

        def access(path, mode, *args, **kwargs):
            if Path(path) == folder and mode & os.W_OK:
                return False
            return real(path, mode, *args, **kwargs)

        monkeypatch.setattr(os, "access", access)
    yield folder
    folder.chmod(0o755)


# --- the folder commands --------------------------------------------------------------


@pytest.mark.parametrize("command", COMMANDS, ids=IDS)
def test_a_foreign_folder_is_refused_and_left_as_it_was(command, tmp_path, capsys, monkeypatch):
    out = tmp_path / "mine"
    _user_folder(out, extra=command.writes[:1])
    before = _tree(out)
    work = _stub(monkeypatch, command, out)
    assert main(command.argv(out, tmp_path / "inputs")) == 2
    err = _one_line_error(capsys)
    assert "--force" in err and "holds no gocfdr output" in err
    assert work.calls == 0
    assert _tree(out) == before  # byte for byte, and no new file (no lock, no marker)


@pytest.mark.parametrize("command", COMMANDS, ids=IDS)
def test_force_writes_only_the_commands_files(command, tmp_path, capsys, monkeypatch):
    out = tmp_path / "mine"
    _user_folder(out)
    work = _stub(monkeypatch, command, out)
    assert main([*command.argv(out, tmp_path / "inputs"), "--force"]) == 0
    assert work.calls == 1
    for rel, data in USER_FILES.items():
        assert (out / rel).read_bytes() == data
    marker = _marker(out)
    assert marker["command"] == command.name.removesuffix(" --from")
    assert marker["files"] == sorted(command.writes)
    assert marker["kept"] == sorted(USER_FILES)
    _no_residue(out)


@pytest.mark.parametrize("command", COMMANDS, ids=IDS)
def test_a_rerun_into_its_own_folder_needs_no_force(command, tmp_path, monkeypatch):
    out = tmp_path / "run"
    work = _stub(monkeypatch, command, out)
    assert main(command.argv(out, tmp_path / "inputs")) == 0
    assert main(command.argv(out, tmp_path / "inputs")) == 0
    assert work.calls == 2
    assert _marker(out)["files"] == sorted(command.writes) and "kept" not in _marker(out)
    _no_residue(out)


@pytest.mark.parametrize("command", COMMANDS, ids=IDS)
def test_a_path_under_a_file_is_refused_before_the_work(command, tmp_path, capsys, monkeypatch):
    (tmp_path / "afile").write_text("user data\n")
    out = tmp_path / "afile" / "sub"
    work = _stub(monkeypatch, command, out)
    assert main(command.argv(out, tmp_path / "inputs")) == 2
    assert "a part of the path is a file" in _one_line_error(capsys)
    assert work.calls == 0
    assert (tmp_path / "afile").read_text() == "user data\n"


@pytest.mark.parametrize("command", COMMANDS, ids=IDS)
def test_an_unwritable_folder_is_refused_before_the_work(
    command, tmp_path, capsys, monkeypatch, unwritable
):
    out = unwritable / "out"
    work = _stub(monkeypatch, command, out)
    assert main(command.argv(out, tmp_path / "inputs")) == 2
    err = _one_line_error(capsys)
    assert "cannot create folder" in err and "Permission denied" in err
    assert work.calls == 0
    assert list(unwritable.iterdir()) == []


def test_a_folder_of_another_command_is_refused(tmp_path, capsys, monkeypatch):
    dataset, slm = COMMANDS[2], COMMANDS[5]
    out = tmp_path / "data"
    _stub(monkeypatch, dataset, out)
    assert main(dataset.argv(out, tmp_path)) == 0
    capsys.readouterr()
    before = _tree(out)
    work = _stub(monkeypatch, slm, out)
    assert main(slm.argv(out, tmp_path)) == 2
    assert "holds the output of `gocfdr perception dataset`" in _one_line_error(capsys)
    assert work.calls == 0 and _tree(out) == before


def test_a_run_folder_is_refused_by_the_other_commands(tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    assert main(["run", str(FADING), "--out", str(out), *RUN_FAST]) == 0
    before = _tree(out)
    work = _stub(monkeypatch, COMMANDS[0], out)
    assert main(COMMANDS[0].argv(out, tmp_path)) == 2
    assert "holds a `gocfdr run`" in _one_line_error(capsys)
    assert work.calls == 0 and _tree(out) == before


def test_a_failure_before_the_first_file_leaves_nothing(tmp_path, capsys, monkeypatch):
    """The command's own check inside the work refuses (exit 2) after the folder was made:
    the folder, its marker, its lock and a temporary file of the work are all gone."""
    out = tmp_path / "new" / "run"

    def refuse(data, out_dir, *args, **kwargs):
        (out_dir / "checkpoint").mkdir()
        (out_dir / "checkpoint" / "state.tmp").write_bytes(b"half")
        raise ScenarioError("train.jsonl is missing", path="--data")

    monkeypatch.setattr("gocfdr_des.slm.train.train", refuse)
    assert main(COMMANDS[6].argv(out, tmp_path)) == 2
    assert "train.jsonl is missing" in _one_line_error(capsys)
    assert not (tmp_path / "new").exists()


def test_stale_temporary_files_of_the_command_are_removed(tmp_path, monkeypatch):
    """A killed run left a temporary file in its folder: the next run removes it before its
    work, and a temporary file the user had in a folder taken with --force stays."""
    command = COMMANDS[5]
    out = tmp_path / "data"
    (out / "episodes").mkdir(parents=True)
    (out / "episodes" / "mine.tmp").write_text("the user's")
    _stub(monkeypatch, command, out)
    assert main([*command.argv(out, tmp_path), "--force"]) == 0
    (out / "episodes" / "task_a_001.tmp").write_text("half an episode")
    seen = []

    def work(out_dir, *args, **kwargs):
        seen.append(sorted(p.name for p in (out_dir / "episodes").iterdir()))
        return command.result

    monkeypatch.setattr(command.stub, work)
    assert main(command.argv(out, tmp_path)) == 0
    assert seen == [["mine.tmp", "task_a_000.json"]]
    assert (out / "episodes" / "mine.tmp").read_text() == "the user's"


# --- the single-file outputs ----------------------------------------------------------


@dataclass(frozen=True)
class FileCommand:
    name: str
    argv: Callable[[Path, Path], list[str]]
    stub: str
    result: Any
    ours: str  # a file the command wrote


FILE_COMMANDS = [
    FileCommand(
        "perception evaluate",
        lambda out, inputs: [
            "perception",
            "evaluate",
            "--data",
            str(_file(inputs / "data" / "manifest.json")),
            "--weights",
            str(_file(inputs / "weights" / "segnet.pt")),
            "--out",
            str(out),
        ],
        "gocfdr_des.perception.evaluate.evaluate",
        {"segmentation": {"mask_iou_mean": None}, "relations": {}},
        json.dumps({"segmentation": {}, "relations": {}, "split": "test"}),
    ),
    FileCommand(
        "profile --table",
        lambda out, inputs: [
            "profile",
            "--table",
            "--compare",
            str(_file(inputs / "measured" / "profile.yaml", "name: m\n")),
            "--out",
            str(out),
        ],
        "gocfdr_des.perception.projection_table.comparison_markdown",
        "# Perception stage times\n\n| Stage | m |\n",
        "# Perception stage times\n\n| Stage | old |\n",
    ),
]
FILE_IDS = [c.name.replace(" ", "_") for c in FILE_COMMANDS]


def _file_stub(monkeypatch, command: FileCommand, out: Path) -> list[int]:
    calls: list[int] = []

    def work(*args, **kwargs):
        calls.append(1)
        if "evaluate" in command.name:
            out.write_text(json.dumps({**command.result, "split": "test"}))
        return command.result

    monkeypatch.setattr(command.stub, work)
    return calls


@pytest.mark.parametrize("command", FILE_COMMANDS, ids=FILE_IDS)
def test_a_users_file_is_not_replaced_without_force(command, tmp_path, capsys, monkeypatch):
    out = tmp_path / "result.out"
    out.write_text("the user's own\n")
    calls = _file_stub(monkeypatch, command, out)
    assert main(command.argv(out, tmp_path)) == 2
    assert "--force" in _one_line_error(capsys)
    assert calls == [] and out.read_text() == "the user's own\n"
    assert main([*command.argv(out, tmp_path), "--force"]) == 0
    assert calls == [1] and out.read_text() != "the user's own\n"


@pytest.mark.parametrize("command", FILE_COMMANDS, ids=FILE_IDS)
def test_its_own_file_is_replaced_without_force(command, tmp_path, monkeypatch):
    out = tmp_path / "result.out"
    out.write_text(command.ours)
    calls = _file_stub(monkeypatch, command, out)
    assert main(command.argv(out, tmp_path)) == 0
    assert calls == [1]


@pytest.mark.parametrize("where", ["a_folder", "under_a_file", "unwritable"])
@pytest.mark.parametrize("command", FILE_COMMANDS, ids=FILE_IDS)
def test_a_bad_output_file_is_refused_before_the_work(
    command, where, tmp_path, capsys, monkeypatch, unwritable
):
    (tmp_path / "afile").write_text("user data\n")
    out = {
        "a_folder": tmp_path,
        "under_a_file": tmp_path / "afile" / "x.out",
        "unwritable": unwritable / "x.out",
    }[where]
    calls = _file_stub(monkeypatch, command, out)
    assert main(command.argv(out, tmp_path)) == 2
    words = {"a_folder": "is a folder", "under_a_file": "part of the path is a file"}
    assert words.get(where, "Permission denied") in _one_line_error(capsys)
    assert calls == [] and (tmp_path / "afile").read_text() == "user data\n"


# --- claims ---------------------------------------------------------------------------


def _claims(reports: Path, *extra: str) -> list[str]:
    return ["claims", str(reports), "--scenarios", str(PAPER), *extra]


@pytest.fixture
def no_claims(monkeypatch):
    """Judging the claims fails the test: each refusal comes before it."""

    def refuse(*args, **kwargs):
        raise AssertionError("the claims were built before the folder was checked")

    monkeypatch.setattr("gocfdr_des.reporting.claims.build_claims", refuse)


@pytest.mark.parametrize("where", ["missing", "empty", "root", "a_file"])
def test_claims_refuse_a_folder_without_runs(where, tmp_path, capsys, no_claims):
    (tmp_path / "empty").mkdir()
    (tmp_path / "a_file").write_text("user data\n")
    reports = {
        "missing": tmp_path / "missing",
        "empty": tmp_path / "empty",
        "root": Path("/"),
        "a_file": tmp_path / "a_file",
    }[where]
    before = _tree(tmp_path)
    assert main(_claims(reports)) == 2
    err = _one_line_error(capsys)
    assert "REPORTS" in err
    assert _tree(tmp_path) == before
    assert where != "root" or not Path("/CLAIMS.md").exists()


def _report_tree(tmp_path: Path) -> Path:
    tree = tmp_path / "paper"
    tree.mkdir()
    for run in (REPO / "reports" / "paper").iterdir():
        if run.is_dir():
            (tree / run.name).symlink_to(run)
    return tree


def test_claims_keep_a_users_claims_file_unless_forced(tmp_path, capsys, monkeypatch):
    tree = _report_tree(tmp_path)
    (tree / "CLAIMS.md").write_text("my own claims\n")
    monkeypatch.setattr("gocfdr_des.reporting.claims.build_claims", lambda *a: [])
    assert main(_claims(tree)) == 2
    assert "--force" in _one_line_error(capsys)
    assert (tree / "CLAIMS.md").read_text() == "my own claims\n"
    assert main(_claims(tree, "--force")) == 0
    assert (tree / "CLAIMS.md").read_text().startswith("# Claims of the paper")
    assert main(_claims(tree)) == 0  # its own file: replaced without --force


# --- gocfdr run and batch -------------------------------------------------------------


def test_a_refused_run_leaves_no_lock(tmp_path, capsys):
    out = tmp_path / "mine"
    _user_folder(out)
    before = _tree(out)
    assert main(["run", str(FADING), "--out", str(out), *RUN_FAST]) == 2
    assert "--force" in _one_line_error(capsys)
    assert _tree(out) == before


def test_a_run_leaves_no_lock_and_no_stale_temporary_file(tmp_path):
    """A killed point write left its temporary file in points/: a resumed run removes it,
    and no lock file stays after either run."""
    out = tmp_path / "run"
    argv = ["run", str(FADING), "--out", str(out), *RUN_FAST]
    assert main(argv) == 0
    _no_residue(out)
    stale = out / "points" / ".point-00001-edge.parquet.ab12cd_e.tmp"
    stale.write_bytes(b"half a point")
    assert main([*argv, "--resume"]) == 0
    _no_residue(out)


def test_run_refuses_an_unwritable_folder_before_the_work(
    tmp_path, capsys, monkeypatch, unwritable
):
    def refuse(*args, **kwargs):
        raise AssertionError("a point ran before the folder was checked")

    monkeypatch.setattr("gocfdr_des.studies.run.run_tasks", refuse)
    assert main(["run", str(FADING), "--out", str(unwritable / "x"), *RUN_FAST]) == 2
    assert "cannot create folder" in _one_line_error(capsys)
    assert list(unwritable.iterdir()) == []


def test_batch_refuses_an_out_root_under_a_file_before_any_run(tmp_path, capsys, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a scenario ran before --out-root was checked")

    monkeypatch.setattr("gocfdr_des.studies.run.run", refuse)
    monkeypatch.setattr("gocfdr_des.studies.batch.run_one_serial", refuse)
    (tmp_path / "afile").write_text("user data\n")
    argv = ["batch", str(FADING), "--out-root", str(tmp_path / "afile" / "reports"), "--quiet"]
    assert main(argv) == 2
    assert "--out-root" in _one_line_error(capsys)


# --- torch's compile caches -----------------------------------------------------------

TORCH_COMMANDS = [c for c in COMMANDS if c.name not in ("profile --from", "cosim export-motions")]
TORCH_COMMANDS.remove(COMMANDS[2])  # perception dataset renders without torch


@pytest.fixture
def private_tmp(tmp_path, monkeypatch):
    """A temporary folder of the test's own, with torch's cache variable unset."""
    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setenv("TMPDIR", str(folder))
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    monkeypatch.delenv("TORCHINDUCTOR_CACHE_DIR", raising=False)
    monkeypatch.delenv("TRITON_CACHE_DIR", raising=False)
    return folder


def _torch_cache_work(command: Command | None, out: Path | None):
    """The stub: what torch does when its compiler modules load (they make their cache
    folder), then the command's files."""

    def work(*args, **kwargs):
        from torch._inductor.runtime.cache_dir_utils import cache_dir

        Path(cache_dir(), "marker").write_text("cache")
        if command is None:
            return iter(["bench"])
        for rel in command.writes:
            _file(out / rel)
        return command.result

    return work


@pytest.mark.parametrize("command", TORCH_COMMANDS, ids=[c.name for c in TORCH_COMMANDS])
def test_a_torch_command_leaves_no_torch_cache(command, tmp_path, monkeypatch, private_tmp):
    out = tmp_path / "out"
    monkeypatch.setattr(command.stub, _torch_cache_work(command, out))
    assert main(command.argv(out, tmp_path / "inputs")) == 0
    assert list(private_tmp.iterdir()) == []
    assert "TORCHINDUCTOR_CACHE_DIR" not in os.environ


def test_bench_leaves_no_torch_cache(monkeypatch, private_tmp, capsys):
    monkeypatch.setattr("gocfdr_des.bench.suite.iter_benchmarks", _torch_cache_work(None, None))
    assert main(["bench", "--only", "slm"]) == 0
    assert list(private_tmp.iterdir()) == []


def test_evaluate_leaves_no_torch_cache(tmp_path, monkeypatch, private_tmp):
    command = FILE_COMMANDS[0]
    out = tmp_path / "accuracy.json"
    work = _torch_cache_work(None, None)
    monkeypatch.setattr(command.stub, lambda *a, **k: (work(), command.result)[1])
    assert main(command.argv(out, tmp_path / "inputs")) == 0
    assert list(private_tmp.iterdir()) == []


def test_profile_refuses_a_foreign_frames_folder_before_the_work(tmp_path, capsys, monkeypatch):
    """``--data`` without a dataset manifest is rendered into: an output folder too."""
    data = tmp_path / "frames"
    _user_folder(data)
    before = _tree(data)
    work = _stub(monkeypatch, COMMANDS[0], tmp_path / "out")
    argv = ["profile", "--out", str(tmp_path / "out"), "--data", str(data)]
    assert main(argv) == 2
    assert "--data" in _one_line_error(capsys)
    assert work.calls == 0 and _tree(data) == before
    assert not (tmp_path / "out").exists()


def test_claims_name_a_missing_report_folder_first(tmp_path, capsys, no_claims):
    assert main(["claims", str(tmp_path / "paper")]) == 2
    assert "REPORTS" in _one_line_error(capsys)
    assert list(tmp_path.iterdir()) == []
