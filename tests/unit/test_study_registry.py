"""The study-kind registry: each scenario matches exactly one kind, and a run directory's
manifest names the kind that rebuilds its report."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from gocfdr_des.results import files
from gocfdr_des.scenario.loader import load_scenario
from gocfdr_des.studies.registry import STUDY_KINDS, kind_of, kind_of_run

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def test_registry_names_every_kind() -> None:
    assert list(STUDY_KINDS) == ["latency", "fdr", "sensitivity", "cosim"]
    assert all(kind.name == name for name, kind in STUDY_KINDS.items())


@pytest.mark.parametrize(
    ("path", "expected"),
    [
        ("paper/table2_rgbd.yaml", "latency"),
        ("examples/online_step.yaml", "latency"),
        ("paper/fdr_ablation_sg.yaml", "fdr"),
        ("paper/cosim_task_level.yaml", "cosim"),
        ("paper/sensitivity_fdr_frameworks.yaml", "sensitivity"),
        ("paper/sensitivity_table2_rgbd.yaml", "sensitivity"),
    ],
)
def test_kind_of_scenario(path: str, expected: str) -> None:
    spec = load_scenario(SCENARIOS / path).spec
    assert kind_of(spec).name == expected
    assert [k.name for k in STUDY_KINDS.values() if k.matches(spec)] == [expected]


@pytest.mark.parametrize("kind", ["latency", "fdr", "cosim"])
def test_kind_of_run_reads_the_manifest(tmp_path: Path, kind: str) -> None:
    (tmp_path / files.MANIFEST_JSON).write_text(json.dumps({"kind": kind}))
    assert kind_of_run(tmp_path).name == kind


def test_manifest_without_kind_is_latency(tmp_path: Path) -> None:
    assert kind_of_run(tmp_path).name == "latency"
    (tmp_path / files.MANIFEST_JSON).write_text(json.dumps({"scenario": "old"}))
    assert kind_of_run(tmp_path).name == "latency"


def test_the_report_batch_runs_the_fast_tables_first_and_the_cosimulation_last() -> None:
    from gocfdr_des.scenario.loader import load_scenario
    from gocfdr_des.studies.batch import planned_order
    from gocfdr_des.studies.registry import kind_of

    from helpers import shipped_scenarios

    scenarios = [load_scenario(p) for p in shipped_scenarios() if p.parent.name != "bench"]
    kinds = [kind_of(s.spec).name for s in planned_order(scenarios)]
    assert kinds == sorted(kinds, key=["latency", "fdr", "sensitivity", "cosim"].index)
    assert kinds[0] == "latency" and kinds[-1] == "cosim"
