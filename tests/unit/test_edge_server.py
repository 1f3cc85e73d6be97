"""The edge server: exclusive requests queue on the pool, continuous batching steps a
model's concurrent requests together (checked against the roofline's closed forms)."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
import simpy
from pydantic import ValidationError

from gocfdr_des.frameworks.registry import framework_plan
from gocfdr_des.frameworks.serving import CallCost
from gocfdr_des.scenario.fdr_schema import BatchingConfig
from gocfdr_des.scenario.loader import load_scenario
from gocfdr_des.sim.edge_server import EdgeServer, ServingMode
from gocfdr_des.sim.gpu_pool import GpuPool
from tests.helpers import REPO

CONTINUOUS = ServingMode.from_config(BatchingConfig(mode="continuous"), "vllm")


@cache
def _round(framework: str) -> CallCost:
    spec = load_scenario(REPO / "scenarios/paper/fdr_frameworks.yaml").spec
    assert spec.fdr is not None
    spec = spec.model_copy(update={"fdr": spec.fdr.model_copy(update={"framework": framework})})
    return framework_plan(spec).recovery.rounds[0]


def _serve(cost: CallCost, requests: int, mode: ServingMode) -> tuple[list[float], EdgeServer]:
    env = simpy.Environment()
    server = EdgeServer(env, GpuPool(env, 4), mode)
    ends: list[float] = []

    def one():
        yield from server.serve(cost, np.random.default_rng(0), 1)
        ends.append(env.now)

    for _ in range(requests):
        env.process(one())
    env.run()
    assert server.pool.free == 4  # every hold is released
    return ends, server


@pytest.mark.parametrize("framework", ["goc", "textual_constraint"])
def test_a_lone_batched_request_takes_its_roofline_time(framework: str) -> None:
    """One request alone: the engine's steps are the cost model's prefill and decode steps
    (within 3 %: the engine charges one more step overhead and no batch-one TTFT rounding)."""
    cost = _round(framework)
    assert cost.timing is not None
    (alone,), _ = _serve(cost, 1, CONTINUOUS)
    assert alone == pytest.approx(cost.timing.total_s, rel=0.03)


def test_exclusive_requests_of_a_four_gpu_model_queue_one_after_another() -> None:
    cost = _round("spatial_constraint")  # 90B on all four GPUs
    assert cost.gpus == 4
    ends, _ = _serve(cost, 4, ServingMode())
    assert sorted(ends) == pytest.approx([cost.mean_s * k for k in (1, 2, 3, 4)])


def test_continuous_batching_reads_the_weights_once_for_concurrent_requests() -> None:
    """Eight concurrent decodes of a memory-bound model: far less than eight times one, and
    never less than one alone."""
    cost = _round("spatial_constraint")
    (alone,), _ = _serve(cost, 1, CONTINUOUS)
    ends, server = _serve(cost, 8, CONTINUOUS)
    assert alone <= max(ends) < 2.0 * alone
    assert server.mean_batch()[cost.call.model] > 6  # one replica: 90B on all four GPUs


def test_api_and_measured_requests_are_not_batched() -> None:
    cost = _round("goc")
    env = simpy.Environment()
    server = EdgeServer(env, GpuPool(env, 1), CONTINUOUS)
    assert server.batches(cost)
    unmodelled = CallCost(cost.call, cost.gpus, 10, 10, 0, cost.timing)
    assert not server.batches(unmodelled)
    assert not EdgeServer(env, GpuPool(env, 1)).batches(cost)


def test_the_batching_section_rejects_bad_values() -> None:
    with pytest.raises(ValidationError, match="per-request step cost -1"):
        BatchingConfig(per_request=-1.0)
    with pytest.raises(ValidationError):
        BatchingConfig(mode="static")
    assert (
        ServingMode.from_config(
            BatchingConfig(mode="continuous", per_request=2e-5), None
        ).per_request_s
        == 2e-5
    )


def _fdr_summary(tmp_path, mode: str):
    import pandas as pd

    from gocfdr_des import run

    overrides = [
        "sweep.grid.fdr.framework=[textual_constraint]",
        "sweep.grid.fdr.task=[workpiece_sorting]",
        "sweep.grid.fdr.fault=[object_drop]",
        "replications.count=4",
        f"fdr.serving.batching.mode={mode}",
    ]
    out = tmp_path / mode
    run(
        load_scenario(REPO / "scenarios/paper/fdr_frameworks.yaml", overrides),
        out,
        progress=False,
        executor="serial",
    )
    return pd.read_csv(out / "fdr_summary.csv").iloc[0]


def test_continuous_batching_lets_checks_and_recoveries_share_the_vlm(tmp_path) -> None:
    """The textual baseline's per-check VLM request and its constraint writing use one 90B
    model on all four GPUs: exclusive, a recovery round queues behind them (about 2 s per
    fault); batched, it joins their engine steps (measured 0.03 s)."""
    exclusive = _fdr_summary(tmp_path, "exclusive")
    continuous = _fdr_summary(tmp_path, "continuous")
    assert exclusive["queueing_mean_s"] > 1.0
    assert continuous["queueing_mean_s"] < 0.25 * exclusive["queueing_mean_s"]
    assert continuous["fdr_mean_s"] < exclusive["fdr_mean_s"]


def test_requests_spread_over_the_replicas_the_pool_holds() -> None:
    """A 1B model on one GPU has four replicas on four GPUs: eight concurrent requests run
    two per replica, side by side."""
    cost = _round("goc")
    assert cost.gpus == 1
    ends, server = _serve(cost, 8, CONTINUOUS)
    assert len(server.engines[cost.call.model]) == 4
    assert server.mean_batch()[cost.call.model] == pytest.approx(2.0)
    (alone,), _ = _serve(cost, 1, CONTINUOUS)
    assert max(ends) < 1.1 * alone
