"""The reproducibility contract: what `gocfdr diff` calls identical, reproduced or different,
and the environment every manifest records.

Same lock, same machine: byte-identical results (a scenario run twice). Another machine:
numbers within a relative 1e-9 (a printed number may flip its last rounded digit); the
co-simulation as a statistical population (Fisher exact and Welch tests, Holm at 1 %)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import pytest

from gocfdr_des import load_scenario, run
from gocfdr_des.cli import main
from gocfdr_des.results.compare import compare_runs, compare_trees
from gocfdr_des.results.compare_episodes import compare_episodes, holm_rejections
from gocfdr_des.results.compare_files import numbers_close, text_close
from gocfdr_des.results.environment import differences, environment, fingerprint

from helpers import REPO

QUICK = REPO / "scenarios" / "paper" / "table2_rgbd.yaml"


@pytest.fixture(scope="module")
def quick_runs(tmp_path_factory):
    """The same scenario run twice into two trees (group/name as make reports lays out)."""
    root = tmp_path_factory.mktemp("twice")
    for side in ("a", "b"):
        run(load_scenario(QUICK), root / side / "paper" / "table2_rgbd", progress=False)
    return root / "a", root / "b"


@pytest.mark.repro
def test_same_lock_same_machine_gives_byte_identical_results(quick_runs) -> None:
    a, b = quick_runs
    result = compare_trees(a, b, exact=True)
    assert result.ok and [v.verdict for v in result.verdicts] == ["identical"], result.lines()
    assert result.environment == []  # one fingerprint
    for name in ("breakdown.csv", "thresholds.json", "samples.parquet", "summary.csv"):
        path = "paper/table2_rgbd/" + name
        assert (a / path).read_bytes() == (b / path).read_bytes(), name


def test_a_number_moved_below_the_tolerance_is_reproduced_not_identical(quick_runs, tmp_path):
    a, _ = quick_runs
    moved = tmp_path / "moved"
    shutil.copytree(a, moved)
    path = moved / "paper" / "table2_rgbd" / "samples.parquet"
    table = pd.read_parquet(path)
    column = "latency_ms"
    table[column] = table[column] * (1 + 1e-12)
    table.to_parquet(path)
    run_a, run_moved = a / "paper" / "table2_rgbd", moved / "paper" / "table2_rgbd"
    assert compare_runs(run_a, run_moved).verdict == "reproduced"
    assert compare_runs(run_a, run_moved, exact=True).verdict == "differs"
    table[column] = table[column] * (1 + 1e-6)  # far beyond 1e-9
    table.to_parquet(path)
    verdict = compare_runs(run_a, run_moved)
    assert verdict.verdict == "differs" and column in verdict.details[0]


def test_diff_cli_exits_1_on_a_result_that_differs_and_names_it(quick_runs, tmp_path, capsys):
    a, b = quick_runs
    assert main(["diff", str(a), str(b)]) == 0
    changed = tmp_path / "changed"
    shutil.copytree(b, changed)
    path = changed / "paper" / "table2_rgbd" / "thresholds.json"
    data = json.loads(path.read_text())
    data["B1_hz"] *= 1.01
    path.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["diff", str(a), str(changed)]) == 1
    out = capsys.readouterr().out
    assert "differs    paper/table2_rgbd: thresholds.json" in out


def test_a_committed_run_the_batch_leaves_out_is_missing_unless_skipped(
    quick_runs, tmp_path, capsys
):
    a, b = quick_runs
    extra = tmp_path / "committed"
    shutil.copytree(a, extra)
    shutil.copytree(a / "paper" / "table2_rgbd", extra / "paper" / "model_run")
    capsys.readouterr()
    assert main(["diff", str(extra), str(b)]) == 1
    assert "missing    paper/model_run" in capsys.readouterr().out
    assert main(["diff", str(extra), str(b), "--skip", "paper/model_run"]) == 0
    assert "skipped    paper/model_run: not run by this batch" in capsys.readouterr().out
    assert main(["diff", str(extra), str(b), "--skip", "paper/typo"]) == 2
    assert "--skip 'paper/typo' names no committed run" in capsys.readouterr().err


def test_printed_numbers_may_flip_their_last_rounded_digit_only() -> None:
    assert numbers_close("6.224777626", "6.224777625", 1e-9)  # %.10g of two close values
    assert numbers_close("23.7", "23.8", 1e-9)  # one unit in the last printed digit
    assert not numbers_close("23.7", "23.9", 1e-9)
    assert not numbers_close("17", "18", 1e-9)  # a count is equal or different
    assert not numbers_close("23.7", "23.8", 0.0)  # exact mode
    assert text_close("B1 = 23.7 MHz", "B1 = 23.8 MHz", 1e-9)
    assert not text_close("B1 = 23.7 MHz", "B2 = 23.7 MHz", 1e-9)


def test_holm_rejects_in_step_down_order() -> None:
    # closed form: sorted p (0.001, 0.01, 0.03) against 0.05/3, 0.05/2, 0.05/1
    assert holm_rejections([0.03, 0.001, 0.01], 0.05) == [True, True, True]
    assert holm_rejections([0.03, 0.001, 0.03], 0.05) == [False, True, False]
    assert holm_rejections([0.2, 0.3], 0.05) == [False, False]


def _episodes(rng, success_p, fdr_mean_s, points=4, per_point=25) -> pd.DataFrame:
    rows = []
    for point in range(points):
        for rep in range(per_point):
            rows.append(
                {
                    "point": point,
                    "replication": rep,
                    "success": bool(rng.random() < success_p),
                    "detected": True,
                    "collision": False,
                    "fdr_s": rng.normal(fdr_mean_s, 0.5),
                    "detection_s": rng.normal(0.15, 0.02),
                }
            )
    return pd.DataFrame(rows)


def test_episodes_from_one_population_are_reproduced_and_from_another_differ() -> None:
    rng = np.random.default_rng(np.random.SeedSequence(22).spawn(1)[0])
    same = [compare_episodes(_episodes(rng, 0.7, 6.0), _episodes(rng, 0.7, 6.0)) for _ in range(20)]
    assert sum(c.reproduced for c in same) >= 19  # family-wise error 1 %
    other = compare_episodes(_episodes(rng, 0.7, 6.0), _episodes(rng, 0.1, 9.0))
    assert not other.reproduced
    assert {t.column for t in other.rejected} >= {"success", "fdr_s"}


def test_the_manifest_records_packages_cpu_simd_and_blas(quick_runs) -> None:
    a, _ = quick_runs
    manifest = json.loads((a / "paper" / "table2_rgbd" / "manifest.json").read_text())
    env = manifest["environment"]
    assert env["packages"]["numpy"] == np.__version__
    assert env["packages"]["mujoco"] and env["packages"]["simpy"]
    assert env["cpu"] and env["numpy_simd"]["baseline"] and env["blas"]["name"]
    assert fingerprint(env) == fingerprint(environment())
    report = (a / "paper" / "table2_rgbd" / "report.md").read_text()
    assert "## Environment" in report and env["cpu"] in report


def test_environment_differences_name_the_package_and_the_simd_level() -> None:
    before = environment()
    after = json.loads(json.dumps(before))
    after["packages"]["mujoco"] = "0.0.1"
    after["numpy_simd"]["found"] = []
    after["packages"]["torch"] = "9.9"  # an ML extra: no simulator result depends on it
    found = differences(before, after)
    assert any(line.startswith("packages.mujoco:") for line in found)
    assert any(line.startswith("numpy_simd.found:") for line in found)
    assert not any("torch" in line for line in found)
    assert fingerprint(after) != fingerprint(before)
