"""``gocfdr batch``: quick scenarios side by side give the files of one-after-the-other runs,
and a bad worker count is refused with its flag named."""

from __future__ import annotations

from pathlib import Path

import pytest

from gocfdr_des.errors import ScenarioError
from gocfdr_des.studies.batch import run_batch

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
QUICK = [SCENARIOS / "examples/online_step.yaml", SCENARIOS / "paper/fdr_ablation_dt.yaml"]


def _files(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes()
        for p in sorted(root.rglob("*"))
        if p.is_file() and p.name != "manifest.json" and "points" not in p.parts
    }


@pytest.mark.slow
def test_side_by_side_equals_one_after_the_other(tmp_path) -> None:
    apart = run_batch(QUICK, tmp_path / "apart", progress=False, workers=2)
    serial = run_batch(QUICK, tmp_path / "serial", progress=False, workers=1)
    assert [p.name for p in apart] == [p.name for p in serial] == ["online_step", "fdr_ablation_dt"]
    together, alone = _files(tmp_path / "apart"), _files(tmp_path / "serial")
    assert any(name.endswith("report.md") for name in together)
    assert together == alone


@pytest.mark.parametrize("workers", [0, -2, True])
def test_batch_refuses_a_bad_worker_count(tmp_path, workers) -> None:
    with pytest.raises(ScenarioError, match="workers must be a positive integer") as caught:
        run_batch(QUICK, tmp_path, progress=False, workers=workers)
    assert caught.value.path == "--workers"


def test_an_error_while_a_scenario_runs_names_its_file(tmp_path, monkeypatch) -> None:
    import gocfdr_des.studies.run as run_module

    def refuse(*args, **kwargs):
        raise ScenarioError("value 3 breaks the rule", path="cosim.horizon")

    monkeypatch.setattr(run_module, "run", refuse)
    with pytest.raises(ScenarioError) as caught:
        run_batch(QUICK[:1], tmp_path, progress=False, workers=1)
    assert caught.value.path == "cosim.horizon"
    assert str(caught.value).startswith(str(QUICK[0]))
    assert "cosim.horizon: value 3 breaks the rule" in str(caught.value)
