"""The factory benchmark's report (a small factory: no timing assertions, only that the
figures are printed against the target)."""

from __future__ import annotations

from gocfdr_des.bench.factory import TARGET_COUPLING_RATIO, factory_benchmark

from helpers import REPO


def test_the_factory_bench_prints_the_coupling_ratio_against_its_target() -> None:
    text = factory_benchmark(REPO / "scenarios/paper/factory_capacity.yaml", cells=1, repeats=1)
    assert "factory of 1 GoC cells" in text
    assert f"target <= {TARGET_COUPLING_RATIO:g}" in text
    assert "coupling ratio (factory / summed alone)" in text
