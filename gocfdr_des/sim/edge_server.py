"""The edge server's language-model requests: exclusive, or continuous batching per model.

``exclusive`` (the paper's model): a request holds its tensor-parallel group of the
:class:`~gocfdr_des.sim.gpu_pool.GpuPool` for its whole TTFT + TPOT time, so concurrent
requests of one model queue behind each other.

``continuous`` (``fdr.serving.batching.mode``): each deployed model has serving engines
(:class:`~gocfdr_des.compute.batching.BatchEngine`, vLLM-like). A modelled request joins one
engine's waiting queue; while the engine holds any request it holds its model's
tensor-parallel group of the pool (taken at the priority of the request that woke it, so
detection stages and other models' engines queue for the rest) and runs steps back to back:
every step reads the weights once for all its requests
(:func:`~gocfdr_des.compute.batching.step_s`).
A request ends at the end of the step that gives its last token, plus the stack's TTFT
overhead. A request's images cost their encoder once and their cross-attention K/V per
decode step (:func:`~gocfdr_des.compute.batching.image_prefill_s`). Requests with measured
latencies, and API-served ones, are served as in ``exclusive`` (no roofline to batch them
on). A model has ``replicas`` engines (data-parallel; default: one per tensor-parallel
group the pool holds, ``gpus // tp``), each its own weights on its own group; a request
goes to the replica with the fewest requests (ties: the first).
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import simpy

from gocfdr_des.compute.batching import BatchEngine, Request, SchedulerConfig
from gocfdr_des.frameworks.serving import CallCost
from gocfdr_des.results.records import StageRecord
from gocfdr_des.sim.frames import Frame
from gocfdr_des.sim.gpu_pool import GpuPool

if TYPE_CHECKING:
    from gocfdr_des.scenario.fdr_schema import BatchingConfig

__all__ = ["EdgeServer", "ServingMode", "batches_group", "serve_exclusive", "serve_group"]


@dataclass(frozen=True)
class ServingMode:
    """``fdr.serving.batching`` resolved: the mode, the scheduler and the per-request cost."""

    continuous: bool = False
    scheduler: SchedulerConfig = field(default_factory=SchedulerConfig)
    per_request_s: float = 0.0
    replicas: int | None = None  # engines per model (None: gpus // tp)

    @classmethod
    def from_config(cls, batching: BatchingConfig, stack: str | None) -> ServingMode:
        """From a :class:`~gocfdr_des.scenario.fdr_schema.BatchingConfig` (``fitted``: the
        stack's per-request step cost fitted to the published batched runs)."""
        if batching.mode != "continuous":
            return cls()
        per_request = batching.per_request
        if per_request == "fitted":
            from gocfdr_des.compute.batching_validation import per_request_step_s

            per_request = per_request_step_s(stack or "vllm")
        return cls(
            True,
            SchedulerConfig(batching.token_budget, batching.max_running, batching.chunked_prefill),
            float(per_request),
            batching.replicas,
        )


def serve_exclusive(
    env: simpy.Environment, gpus: GpuPool, cost: CallCost, rng: np.random.Generator, priority: int
) -> Generator[simpy.Event, object, tuple[float, float]]:
    """One request on its own tensor-parallel group (queued by ``priority``), or remotely
    for an API model; returns (request time, start time)."""
    request_s = env.now
    if cost.remote:
        yield env.timeout(cost.sample_s(rng))
        return request_s, request_s
    with gpus.request(cost.gpus, priority) as grant:
        yield grant
        start_s = env.now
        yield env.timeout(cost.sample_s(rng))
    return request_s, start_s


@dataclass
class _Ticket:
    """A request's handle on the engine: its completion event and its first step's start."""

    done: simpy.Event
    start_s: float | None = None


class _ModelEngine:
    """One model's engine on the SimPy clock: its scheduler state and its step loop."""

    def __init__(self, env: simpy.Environment, pool: GpuPool, cost: CallCost, mode: ServingMode):
        assert cost.model is not None
        self.env, self.pool, self.gpus = env, pool, cost.gpus
        self.engine = BatchEngine(cost.model, mode.scheduler, mode.per_request_s)
        self.ttft_overhead_s = cost.model.efficiency.ttft_overhead_s
        self.running = False
        self.steps = 0
        self.batch_sum = 0  # requests over all steps (mean batch = batch_sum / steps)

    def submit(self, cost: CallCost, priority: int) -> _Ticket:
        ticket = _Ticket(self.env.event())
        request = Request(
            ticket, max(cost.prompt_tokens, 1), max(cost.output_tokens, 1), cost.image_tokens
        )
        self.engine.add(request)
        if not self.running:
            self.running = True
            self.env.process(self._loop(priority))
        return ticket

    def _loop(self, priority: int) -> Generator[simpy.Event, object, None]:
        env, engine = self.env, self.engine
        with self.pool.request(self.gpus, priority) as grant:
            yield grant
            while not engine.idle:
                start_s = env.now
                step = engine.step(start_s, self.ttft_overhead_s)
                self.steps += 1
                self.batch_sum += step.batch
                for request in engine.running + step.finished:
                    if request.key.start_s is None and (request.read or request.generated):
                        request.key.start_s = start_s
                yield env.timeout(step.duration_s)
                for request in step.finished:
                    assert request.done_s is not None
                    env.timeout(max(0.0, request.done_s - env.now)).callbacks.append(
                        lambda _e, event=request.key.done: event.succeed()
                    )
        self.running = False


class EdgeServer:
    """The edge GPU pool with its serving mode: where every language-model request goes."""

    def __init__(self, env: simpy.Environment, pool: GpuPool, mode: ServingMode | None = None):
        self.env, self.pool = env, pool
        self.mode = mode or ServingMode()
        self.engines: dict[str, list[_ModelEngine]] = {}

    def batches(self, cost: CallCost) -> bool:
        """Whether ``cost``'s request is stepped by its model's engine."""
        return self.mode.continuous and cost.model is not None and not cost.remote

    def serve_mean(
        self, cost: CallCost, priority: int
    ) -> Generator[simpy.Event, object, tuple[float, float]]:
        """A request charged its mean time when exclusive (the baselines' constraint writing
        before each motion); returns (request time, start time)."""
        if self.batches(cost):
            return (yield from self._batched(cost, priority))
        request_s = self.env.now
        with self.pool.request(cost.gpus, priority) as grant:
            yield grant
            start_s = self.env.now
            yield self.env.timeout(cost.mean_s)
        return request_s, start_s

    def serve(
        self, cost: CallCost, rng: np.random.Generator, priority: int
    ) -> Generator[simpy.Event, object, tuple[float, float]]:
        """Serve one request; returns (request time, start time: its first step's start)."""
        if not self.batches(cost):
            return (yield from serve_exclusive(self.env, self.pool, cost, rng, priority))
        return (yield from self._batched(cost, priority))

    def _batched(
        self, cost: CallCost, priority: int
    ) -> Generator[simpy.Event, object, tuple[float, float]]:
        name = cost.call.model
        replicas = self.engines.get(name)
        if replicas is None:
            count = self.mode.replicas or max(1, self.pool.capacity // cost.gpus)
            replicas = self.engines[name] = [
                _ModelEngine(self.env, self.pool, cost, self.mode) for _ in range(count)
            ]
        engine = min(replicas, key=lambda e: len(e.engine.waiting) + len(e.engine.running))
        request_s = self.env.now
        ticket = engine.submit(cost, priority)
        yield ticket.done
        return request_s, ticket.start_s if ticket.start_s is not None else request_s

    def mean_batch(self) -> dict[str, float]:
        """Each model's mean requests per engine step so far (over its replicas)."""
        out = {}
        for name, replicas in self.engines.items():
            steps = sum(e.steps for e in replicas)
            if steps:
                out[name] = sum(e.batch_sum for e in replicas) / steps
        return out


class _Pipeline(Protocol):
    """What :func:`serve_group` needs of a UE pipeline."""

    env: simpy.Environment
    ue: int
    server: EdgeServer | None
    cost_rng: np.random.Generator

    def _check(self, frame: Frame) -> bool: ...


def batches_group(server: EdgeServer | None, items: Sequence[Any]) -> bool:
    """Whether every step of an edge group (its step items) is a request ``server`` batches."""
    return server is not None and all(
        i.costed.call is not None and server.batches(i.costed.call) for i in items
    )


def serve_group(
    pipeline: _Pipeline, frame: Frame, items: Sequence[Any], keep: bool, priority: int
) -> Generator[simpy.Event, object, None]:
    """A UE pipeline's edge group of language-model requests, each one served by its model's
    engine (the check's verdict still comes before the group's on-fault steps)."""
    server = pipeline.server
    assert server is not None
    for costed, stage, _fixed_s, on_fault in items:
        if on_fault and frame.flagged is None and frame.faults and not pipeline._check(frame):
            return
        request_s, start_s = yield from server.serve(costed.call, pipeline.cost_rng, priority)
        if keep:
            frame.steps.append(
                StageRecord(
                    frame=frame.index,
                    stage=stage,
                    location="edge",
                    resource="edge",
                    request_s=request_s,
                    start_s=start_s,
                    end_s=pipeline.env.now,
                    payload_bytes=None,
                    representation=None,
                    ue=pipeline.ue,
                )
            )
