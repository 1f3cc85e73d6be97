"""How a shipped scenario is checked against its committed report (tests/scenarios/
test_catalogue.py and tests/slm/test_committed_adapter.py).

Every shipped scenario validates, runs, and reproduces its committed report: a run capped
to its first replications gives the committed rows of those replications (the committed
reports ran every replication, on the process pool; these runs use other counts and
executors, so the same seed must give the same rows whatever the count or executor).

How closely, is the reproducibility contract (docs/reproducibility.md): on the machine and
lock that made the committed reports (same environment fingerprint) the rows are equal to
the bit; elsewhere the discrete-event kinds agree within a relative 1e-9 on every number,
and the co-simulation's episodes, whose contact physics is chaotic, agree as populations
(per point, no Fisher exact test on the success, detection and collision counts tells
them apart at a family-wise 1 %, Holm).
"""

from __future__ import annotations

import json

import pandas as pd
import pytest

from gocfdr_des import load_scenario, run
from gocfdr_des.results.compare import ALPHA, REL_TOL
from gocfdr_des.results.compare_episodes import compare_episodes
from gocfdr_des.results.environment import environment, fingerprint

from helpers import REPO, shipped_scenarios

MODEL_IN_LOOP = {p for p in shipped_scenarios() if "recovery_model" in p.read_text()}
"""Scenarios with the recovery SLM in the loop (checked by tests/slm/test_committed_adapter.py,
a file of its own, so that the model's load runs beside the catalogue's other scenarios)."""

LONG_RUNS = {p for p in shipped_scenarios() if p.read_text().startswith("# long run:")}
"""Co-simulation sweeps that `make reports` copies (make long-runs reruns them; the
Makefile's LONG_SCENARIOS, by the same first line): checked on their first task only,
every variant of it."""

FACTORY = {p for p in shipped_scenarios() if p.read_text().startswith("# factory run:")}
"""The factory capacity study (make factory; copied by make reports): checked on one
factory size, bandwidth and GPU count (every framework) by test_catalogue_factory.py."""

COSIM = {
    p
    for p in shipped_scenarios()
    if "\ncosim:" in p.read_text() and p not in LONG_RUNS | MODEL_IN_LOOP | FACTORY
}
"""The co-simulation scenarios that `make reports` reruns (checked by
tests/scenarios/test_catalogue_cosim.py; the long runs by test_catalogue_long_runs.py):
files of their own, so that pytest's per-file distribution spreads the heavy checks over
the workers."""

#: the per-replication table of each study kind (file, and how to read it)
PER_REPLICATION = {
    "latency": "samples.parquet",
    "fdr": "fdr_samples.parquet",
    "cosim": "cosim_episodes.csv",
}


def _kind(scenario) -> str:
    if scenario.spec.sensitivity is not None:
        return "sensitivity"
    if scenario.spec.fdr is None:
        return "latency"
    return "cosim" if scenario.spec.cosim is not None else "fdr"


#: run settings, not results (this test turns rendering off where the committed run had it on)
RUN_SETTINGS = ["rendered"]


def _read(path) -> pd.DataFrame:
    table = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    return table.drop(columns=RUN_SETTINGS, errors="ignore")


def _first_replications(table: pd.DataFrame, count: int) -> pd.DataFrame:
    part = table[table["replication"] < count]
    return part.sort_values(list(part.columns[: min(8, len(part.columns))]), kind="stable")


def _made_here(committed) -> bool:
    """Whether the committed run was made in this environment (same fingerprint)."""
    recorded = json.loads((committed / "manifest.json").read_text()).get("environment")
    return bool(recorded) and fingerprint(recorded) == fingerprint(environment())


def _as_committed(fresh: pd.DataFrame, expected: pd.DataFrame) -> pd.DataFrame:
    """A CSV carries no dtypes: a float column whose first replications are whole numbers
    (a false-alarm halt of 0.0) reads as integers, a text column they leave empty as
    floats; compare such a column as the committed one's dtype."""
    widen = {}
    for c in fresh.columns:
        if c not in expected.columns:
            continue
        whole = pd.api.types.is_integer_dtype(fresh[c])
        if whole and pd.api.types.is_float_dtype(expected[c]):
            widen[c] = "float64"
        elif fresh[c].isna().all() and not pd.api.types.is_numeric_dtype(expected[c]):
            widen[c] = expected[c].dtype
    return fresh.astype(widen) if widen else fresh


def _assert_reproduced(kind: str, fresh: pd.DataFrame, expected: pd.DataFrame, exact: bool):
    fresh, expected = fresh.reset_index(drop=True), expected.reset_index(drop=True)
    fresh = _as_committed(fresh, expected)
    # a difference here means a changed model or a stale committed report (make reports)
    if exact:
        pd.testing.assert_frame_equal(fresh, expected, check_exact=True)
    elif kind == "cosim":
        result = compare_episodes(expected, fresh, alpha=ALPHA)
        assert result.reproduced, result.lines()
    else:
        pd.testing.assert_frame_equal(fresh, expected, check_exact=False, rtol=REL_TOL, atol=0)


def check_reproduces(path, tmp_path) -> None:
    """The scenario's first replications, run here, reproduce its committed report."""
    scenario = load_scenario(path)
    kind = _kind(scenario)
    if kind == "sensitivity":
        _check_sensitivity(scenario, path)
        return
    limit = 1 if kind == "cosim" else 4  # MuJoCo episodes cost seconds each
    cap = [] if scenario.spec.replications.count <= limit else [f"replications.count={limit}"]
    if path in LONG_RUNS:
        cap.append("sweep.grid.fdr.task=[workpiece_sorting]")
    if kind == "cosim" and scenario.name != "cosim_task_level":
        cap.append("cosim.render.episodes=0")  # one scenario's media are enough to check
    elif kind == "cosim":  # rendered on the CPU: small frames, one a second, are enough
        cap += ["cosim.render.width=128", "cosim.render.height=96", "cosim.render.gif_fps=1"]
    # the committed reports ran on the process pool: one co-simulation scenario runs serial
    # (executor invariance of the cosim kind), the other on 2 workers like the others (half
    # the wall time of its 9 MuJoCo points on 2 cores)
    # and one with the recovery SLM in the loop: one process loads the model once
    in_loop = any(p.spec.cosim and p.spec.cosim.recovery_model for p in scenario.points)
    serial = kind == "cosim" and (scenario.name == "cosim_task_level" or in_loop)
    executor = {"executor": "serial"} if serial else {"workers": 2}
    out = tmp_path / "run"
    run(load_scenario(path, cap), out, progress=False, **executor)
    assert (out / "report.md").is_file()
    if kind == "cosim" and "cosim.render.episodes=0" not in cap:  # rendered headless
        assert list((out / "media").glob("*.gif"))
        assert list((out / "media").glob("*_fault.png"))
    committed = REPO / "reports" / path.parent.name / path.stem
    if not committed.is_dir():
        assert path.parent.name == "bench", f"{path} has no committed report: make reports"
        return
    name = PER_REPLICATION[kind]
    fresh = _first_replications(_read(out / name), limit)
    expected = _first_replications(_read(committed / name), limit)
    if path in LONG_RUNS:  # the capped run covers its first task only
        expected = expected[expected["task"].isin(set(fresh["task"]))]
    assert len(fresh) > 0
    _assert_reproduced(kind, fresh, expected, exact=_made_here(committed))


#: the factory points the catalogue reruns (one replication): 4 cells, 5 MHz, 4 GPUs, GoC
#: and the spatial baseline (the textual one's factories render and segment a frame per
#: description: tests/cosim/test_factory.py runs it)
FACTORY_CAP = [
    "replications.count=1",
    "sweep.grid.fdr.framework=[goc, spatial_constraint]",
    "sweep.grid.cosim.factory.cells=[4]",
    "sweep.grid.fdr.serving.gpus=[4]",
    "sweep.grid.channel.uplink.bandwidth=[5 MHz]",
]


def check_factory_reproduces(path, tmp_path) -> None:
    """The factory study's 4-cell points at 5 MHz on 4 GPUs (GoC and the spatial baseline),
    replication 0, run here, reproduce their committed rows (every cell)."""
    out = tmp_path / "run"
    run(load_scenario(path, FACTORY_CAP), out, progress=False, executor="serial")
    assert (out / "report.md").is_file() and (out / "capacity.png").is_file()
    committed = REPO / "reports" / path.parent.name / path.stem
    fresh = _first_replications(_read(out / "cosim_episodes.csv"), 1)
    expected = _read(committed / "cosim_episodes.csv")
    chosen = (
        (expected["cells"] == 4)
        & (expected["edge_gpus"] == 4)
        & (expected["bandwidth_hz"] == 5e6)
        & (expected["replication"] == 0)
    )
    expected = _first_replications(expected[chosen], 1)
    # the capped sweep numbers its points afresh: compare them by framework
    numbers = dict(zip(expected["framework"], expected["point"], strict=False))
    fresh = fresh.assign(point=fresh["framework"].map(numbers))
    fresh = _first_replications(fresh[expected.columns.intersection(fresh.columns)], 1)
    expected = expected[fresh.columns]
    expected = expected[expected["framework"].isin(set(fresh["framework"]))]
    assert len(fresh) == len(expected) == 8  # 2 frameworks x 4 cells
    _assert_reproduced("cosim", fresh, expected, exact=_made_here(committed))


def _check_sensitivity(scenario, path) -> None:
    """A sensitivity analysis costs minutes in full: re-evaluate its nominal and first two
    tornado evaluations and compare them with the committed evaluations table."""
    from gocfdr_des.studies.sensitivity.kind import tasks
    from gocfdr_des.studies.sensitivity.outputs import evaluate

    found = tasks(scenario, None)
    assert found[0].payload.phase == "nominal" and found[1].payload.phase == "tornado"
    fresh = pd.concat([evaluate(t.payload) for t in found[:3]], ignore_index=True)
    committed = REPO / "reports" / path.parent.name / path.stem / "sensitivity_evaluations.csv"
    assert committed.is_file(), f"{path} has no committed report: make reports"
    expected = pd.read_csv(committed).set_index("evaluation")
    for _, row in fresh.iterrows():
        value = expected.loc[row["evaluation"], row["output"]]
        assert row["value"] == pytest.approx(value, rel=1e-9, nan_ok=True), row.to_dict()
