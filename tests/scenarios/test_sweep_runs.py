"""Whole runs: same seed -> same results on every executor; resume after losing points."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import scipy.stats

from gocfdr_des import load_scenario, run
from gocfdr_des.cli import main

from helpers import SCENARIOS

FADING = SCENARIOS / "examples" / "fading_sweep.yaml"
SMALL = [
    "replications.count=6",
    "sweep.grid.channel.uplink.bandwidth=[5 MHz, 50 MHz, 500 MHz]",
]


def _tables(result):
    return result.summary, result.breakdown, result.samples


def test_executors_and_worker_counts_agree(tmp_path) -> None:
    serial = run(load_scenario(FADING, SMALL), tmp_path / "s", progress=False, executor="serial")
    pool = run(load_scenario(FADING, SMALL), tmp_path / "p", progress=False, workers=2)
    for a, b in zip(_tables(serial), _tables(pool), strict=True):
        pd.testing.assert_frame_equal(a, b)
    assert serial.thresholds == pool.thresholds


@pytest.mark.slow
def test_dask_local_cluster_agrees(tmp_path) -> None:
    distributed = pytest.importorskip("distributed")
    serial = run(load_scenario(FADING, SMALL), None, progress=False, executor="serial")
    with distributed.LocalCluster(n_workers=2, processes=False, dashboard_address=None) as c:
        dask = run(
            load_scenario(FADING, SMALL),
            tmp_path / "d",
            progress=False,
            executor="dask",
            dask_address=c.scheduler_address,
        )
    for a, b in zip(_tables(serial), _tables(dask), strict=True):
        pd.testing.assert_frame_equal(a, b)


def test_resume_recomputes_only_missing_points(tmp_path) -> None:
    out = tmp_path / "run"
    first = run(load_scenario(FADING, SMALL), out, progress=False, executor="serial")
    lost = out / "points" / "point-00001-edge.parquet"
    kept = out / "points" / "point-00000-edge.parquet"
    stamp = kept.stat().st_mtime_ns
    lost.unlink()
    again = run(load_scenario(FADING, SMALL), out, progress=False, executor="serial", resume=True)
    assert lost.is_file()
    assert kept.stat().st_mtime_ns == stamp  # not rewritten
    pd.testing.assert_frame_equal(first.summary, again.summary)


def test_resume_refuses_another_configuration(tmp_path, capsys) -> None:
    out = tmp_path / "run"
    run(load_scenario(FADING, SMALL), out, progress=False, executor="serial")
    argv = ["run", str(FADING), "--out", str(out), "--resume", "--quiet", "--executor", "serial"]
    argv += [f"--set={s}" for s in SMALL] + ["--set", "channel.uplink.distance=60 m"]
    assert main(argv) == 2
    assert "config" in capsys.readouterr().err


def _relative_half_width(means_ms: np.ndarray, confidence: float = 0.95) -> float:
    """Student-t half-width of the mean of ``means_ms`` over the mean (the stopping rule)."""
    n = len(means_ms)
    t = scipy.stats.t.ppf(0.5 + confidence / 2, n - 1)
    return float(t * means_ms.std(ddof=1) / np.sqrt(n) / means_ms.mean())


def test_precision_driven_replications_stop_at_the_first_batch_that_meets_the_target() -> None:
    overrides = [
        "replications.target_rel_half_width=0.02",
        "replications.min_count=10",
        "replications.max_count=400",
        "replications.batch=10",
        "sweep.grid.channel.uplink.bandwidth=[50 MHz]",
    ]
    result = run(load_scenario(FADING, overrides), None, progress=False, executor="serial")
    ends = result.summary[result.summary["stage"] == "end_to_end"].set_index("scheme")
    samples = result.samples[result.samples["stage"] == "end_to_end"]
    stopped_early = 0
    for scheme, row in ends.iterrows():
        n = int(row["replications"])
        assert 10 <= n <= 400 and n % 10 == 0, scheme
        means = samples[samples["scheme"] == scheme].groupby("replication")["latency_ms"].mean()
        means = means.sort_index().to_numpy()
        assert len(means) == n
        if n < 400:
            stopped_early += 1
            # met at n replications, not yet at the batch before (recomputed from the samples)
            assert _relative_half_width(means) <= 0.02
            if n > 10:
                assert _relative_half_width(means[: n - 10]) > 0.02
            half = (row["mean_ci_high_ms"] - row["mean_ci_low_ms"]) / 2
            assert half == pytest.approx(_relative_half_width(means) * row["mean_ms"], rel=1e-9)
        else:  # never met at any batch boundary before the cap
            assert all(_relative_half_width(means[:k]) > 0.02 for k in range(10, 400, 10))
    assert stopped_early >= 1  # at 50 MHz the noisier schemes need fewer runs than the cap
    assert ends["replications"].nunique() > 1


@pytest.mark.slow
def test_killed_cli_sweep_resumes_to_the_uninterrupted_result(tmp_path) -> None:
    import signal
    import subprocess
    import sys
    import time

    sets = [
        "--set=replications.count=30",
        "--set=sweep.grid.channel.uplink.bandwidth={logspace: {start: 5 MHz, stop: 1 GHz, num: 12}}",
    ]
    out = tmp_path / "killed"
    argv = [
        sys.executable,
        "-m",
        "gocfdr_des",
        "run",
        str(FADING),
        "--out",
        str(out),
        "--quiet",
        "--executor",
        "serial",
        *sets,
    ]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    points = out / "points"
    while time.monotonic() < deadline and len(list(points.glob("*.parquet"))) < 3:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    finished = sorted(points.glob("*.parquet"))
    assert 3 <= len(finished) < 12, "the sweep should have been killed part-way"
    assert (
        main(
            [
                "run",
                str(FADING),
                "--out",
                str(out),
                "--quiet",
                "--executor",
                "serial",
                "--resume",
                *sets,
            ]
        )
        == 0
    )
    fresh = tmp_path / "fresh"
    assert (
        main(["run", str(FADING), "--out", str(fresh), "--quiet", "--executor", "serial", *sets])
        == 0
    )
    for name in ("summary.csv", "breakdown.csv", "thresholds.json"):
        assert (out / name).read_text() == (fresh / name).read_text(), name


def test_fading_thresholds_survive_unequal_replication_counts() -> None:
    overrides = [
        "replications.target_rel_half_width=0.04",
        "replications.min_count=10",
        "replications.max_count=40",
        "report.bootstrap=50",
        "sweep.grid.channel.uplink.bandwidth={logspace: {start: 10 MHz, stop: 400 MHz, num: 6}}",
    ]
    result = run(load_scenario(FADING, overrides), None, progress=False, executor="serial")
    ends = result.summary[result.summary["stage"] == "end_to_end"]
    assert ends["replications"].nunique() > 1  # schemes stopped at different counts
    des = result.thresholds["groups"][0]["des"]["mean"]
    assert 10e6 < des["B1_hz"] < 400e6
    assert des["B1_replications"] >= 10


def test_pooled_mean_ci_is_centred_and_needs_two_replications() -> None:
    from gocfdr_des.studies.latency.tables import pooled_mean_ci

    values = pd.Series([1.0, 3.0, 2.0, 2.0, 10.0])
    reps = pd.Series([0, 0, 1, 1, 2])
    mean, low, high = pooled_mean_ci(values, reps, 0.95)
    assert mean == pytest.approx(18 / 5)
    assert low < mean < high
    _, low1, high1 = pooled_mean_ci(values, pd.Series([0] * 5), 0.95)
    assert np.isnan(low1) and np.isnan(high1)
    # one sample per replication: the ordinary t interval
    from gocfdr_des.results.statistics import mean_ci

    x = pd.Series([1.0, 2.0, 4.0, 7.0])
    _, lo, hi = pooled_mean_ci(x, pd.Series(range(4)), 0.95)
    ci = mean_ci(x.to_numpy(), 0.95)
    assert (lo, hi) == pytest.approx((ci.low, ci.high))


def test_summary_intervals_equal_the_per_group_pooled_intervals_to_the_bit() -> None:
    """The summary table sums every group's replications in one group-by; its intervals
    must be those of :func:`pooled_mean_ci` on each group alone, bit for bit."""
    from gocfdr_des.studies.latency.tables import pooled_mean_ci, summary_table

    rng = np.random.default_rng(7)
    n = 3000
    faults = pd.DataFrame(
        {
            "point": rng.integers(0, 3, n),
            "scheme": rng.choice(["edge", "local_task"], n),
            "stage": rng.choice(["uplink", "end_to_end"], n),
            "replication": rng.integers(0, 40, n),
            "latency_ms": rng.lognormal(3.0, 1.0, n) * 1e3 / 7.0,
        }
    )
    faults = faults[~((faults["point"] == 2) & (faults["replication"] % 3 == 0))]  # gaps
    points = pd.DataFrame({"point": [0, 1, 2]})
    table = summary_table(faults, points, deadline_s=0.5, quantiles=[0.5, 0.95], confidence=0.95)
    for row in table.itertuples():
        group = faults[
            (faults["point"] == row.point)
            & (faults["scheme"] == row.scheme)
            & (faults["stage"] == row.stage)
        ]
        _, low_ms, high_ms = pooled_mean_ci(group["latency_ms"], group["replication"], 0.95)
        assert (row.mean_ci_low_ms, row.mean_ci_high_ms) == (
            low_ms / 1e3 * 1e3,
            high_ms / 1e3 * 1e3,
        )
        assert row.replications == group["replication"].nunique()
