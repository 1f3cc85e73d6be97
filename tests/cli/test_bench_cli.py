"""``gocfdr bench --only``: the named benchmarks alone, unknown names refused by name."""

from __future__ import annotations

from gocfdr_des.bench.suite import BENCHMARK_NAMES, iter_benchmarks
from gocfdr_des.cli import main


def test_only_runs_the_named_benchmark(capsys) -> None:
    assert main(["bench", "--only", "twin"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("benchmark: digital twin")
    assert "benchmark: detection pipeline" not in out
    assert "target < 2 ms each:" in out


def test_unknown_benchmark_and_bad_run_count_exit_2_naming_them(capsys) -> None:
    assert main(["bench", "--only", "twin", "swep"]) == 2
    err = capsys.readouterr().err
    assert "'swep'" in err and "sweep" in err and "--only" in err
    assert main(["bench", "--only", "sweep", "--sweep-runs", "0"]) == 2
    assert "--sweep-runs: 0 must be between 1 and" in capsys.readouterr().err


def test_the_suite_knows_every_name_the_cli_offers() -> None:
    assert set(BENCHMARK_NAMES) == {
        "pipeline", "cell", "sweep", "cosim", "twin", "factory", "large", "slm", "perception",
    }  # fmt: skip
    try:
        list(iter_benchmarks(20.0, 1, False, only=["nope"]))
    except ValueError as error:
        assert "'nope'" in str(error)
    else:
        raise AssertionError("an unknown benchmark name was accepted")
