"""Continuous batching on one serving engine: the step cost and a vLLM-like scheduler.

A serving engine (vLLM, TensorRT-LLM in-flight batching) runs *steps*. Each step reads the
weights once and processes every token it holds: one decode token of each running request
and prefill chunks of requests still reading their prompt. On the roofline of
:mod:`~gocfdr_des.compute.inference` a step with decode contexts ``c_i`` and prefill chunks
of ``p_j`` new tokens after ``q_j`` already read costs

``max(F / (tp peak MFU), (W + kv (sum c_i + sum q_j)) / (tp bandwidth MBU))
+ all-reduce(tokens) + step overhead``

with ``F = 2 N tokens + sum_j 4 L d p_j (q_j + p_j / 2)`` (``N`` parameters, ``L`` layers,
``d`` attention width; the causal attention of the chunk over its prefix), ``W`` the
weights and ``kv`` the KV bytes per token. Weights are read once per step whatever its
batch; activations and KV grow with it. With one request this is the cost model's own
decode step (:meth:`~gocfdr_des.compute.inference.InferenceCostModel.decode_step_s`), and
its prefill plus one step overhead. A request's images (a vision model's cross-attended
tokens) add their encoder and cross-attention K/V compute once, to the step that starts
the request's prompt (:func:`image_prefill_s`), and their cross-attention K/V to every
step that decodes it.

The scheduler (:class:`BatchEngine`, stated, vLLM-like):

* FCFS: requests are admitted in arrival order while the running set holds fewer than
  ``max_running`` requests and their whole KV (prompt + output) fits the memory left by
  the weights (reserved at admission: no preemption, unlike vLLM's lazy paging);
* a token budget per step (``token_budget``, vLLM's ``max_num_batched_tokens``): decodes
  first, one token each; with ``chunked_prefill`` the rest of the budget goes to prompt
  chunks in admission order; without it a step is either the waiting prompts (whole, up to
  the budget; a longer prompt alone) or the running decodes, prompts first;
* a request's first token comes at the end of the step that reads its prompt's last
  chunk, plus the stack's per-request TTFT overhead; each later step gives one token.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from gocfdr_des.compute.inference import InferenceCostModel

__all__ = [
    "BatchEngine",
    "Request",
    "SchedulerConfig",
    "StepResult",
    "image_prefill_s",
    "static_batch_s",
    "step_s",
]


@dataclass(frozen=True)
class SchedulerConfig:
    """The engine's batching policy (vLLM's names in brackets)."""

    token_budget: int = 8192  # tokens per step (max_num_batched_tokens)
    max_running: int = 256  # requests decoding at once (max_num_seqs)
    chunked_prefill: bool = True

    def __post_init__(self) -> None:
        if self.token_budget < 1 or self.max_running < 1:
            raise ValueError(
                f"token_budget {self.token_budget} and max_running {self.max_running} must be >= 1"
            )


def image_prefill_s(model: InferenceCostModel, image_tokens: int) -> float:
    """The compute of a request's images, once, in the step that starts its prompt: the
    vision encoder and the cross-attention K/V projections of the prefill roofline
    (:meth:`~gocfdr_des.compute.inference.InferenceCostModel.prefill_flops`)."""
    if not image_tokens:
        return 0.0
    card = model.card
    assert card.vision is not None
    kv_width = 2 * card.kv_heads * card.head_dim
    flops = 2 * card.vision.parameters * image_tokens
    flops += 2 * card.cross_attention_layers * card.hidden_size * kv_width * image_tokens
    return flops / model._flops_per_s


def step_s(
    model: InferenceCostModel,
    decode_contexts: list[int],
    prefill_chunks: list[tuple[int, int]],
    per_request_s: float = 0.0,
    extra_bytes: float = 0.0,
) -> float:
    """One engine step: a decode token for each context in ``decode_contexts`` and each
    ``(new tokens, tokens already read)`` prompt chunk of ``prefill_chunks``; ``extra_bytes``
    more is read (the decodes' cross-attention K/V of their images)."""
    card = model.card
    tokens = len(decode_contexts) + sum(p for p, _ in prefill_chunks)
    if tokens == 0:
        return 0.0
    width = card.attention_heads * card.head_dim
    flops = 2 * card.parameters * tokens + sum(
        4 * card.self_attention_layers * width * p * (q + p / 2) for p, q in prefill_chunks
    )
    kv_tokens = sum(decode_contexts) + sum(q for _, q in prefill_chunks)
    traffic = card.text_weight_bytes + kv_tokens * card.kv_bytes_per_token + extra_bytes
    compute_s = flops / model._flops_per_s
    memory_s = traffic / model._bytes_per_s
    requests = len(decode_contexts) + len(prefill_chunks)
    return (
        max(compute_s, memory_s)
        + model._allreduce_s(tokens)
        + model.efficiency.decode_overhead_s
        + per_request_s * (requests - 1)
    )


@dataclass
class Request:
    """One inference request: its prompt and output lengths, and its progress."""

    key: object
    prompt_tokens: int
    output_tokens: int
    image_tokens: int = 0  # vision tokens (cross-attended, not in the prompt)
    read: int = 0  # prompt tokens prefilled
    generated: int = 0
    first_token_s: float | None = None
    done_s: float | None = None

    @property
    def decoding(self) -> bool:
        return self.read == self.prompt_tokens and self.generated < self.output_tokens

    @property
    def context(self) -> int:
        return self.prompt_tokens + self.generated


@dataclass
class StepResult:
    """What one step did: its duration and the requests that got their first token or
    finished at its end."""

    duration_s: float
    first_tokens: list[Request] = field(default_factory=list)
    finished: list[Request] = field(default_factory=list)
    batch: int = 0  # requests in the step
    tokens: int = 0


class BatchEngine:
    """The scheduler's state: waiting and running requests of one model on one engine."""

    def __init__(
        self,
        model: InferenceCostModel,
        config: SchedulerConfig | None = None,
        per_request_s: float = 0.0,
    ):
        self.model = model
        self.per_request_s = per_request_s
        self.config = config or SchedulerConfig()
        self.waiting: deque[Request] = deque()
        self.running: list[Request] = []
        hw = model.hardware
        self.kv_capacity_tokens = int(
            (model.tp * hw.memory_bytes * model.memory_usable_fraction - model.card.weight_bytes)
            // model.card.kv_bytes_per_token
        )
        self._reserved = 0

    def add(self, request: Request) -> None:
        need = request.prompt_tokens + request.output_tokens
        if need > self.kv_capacity_tokens:
            raise ValueError(
                f"a request of {need} tokens needs more KV cache than the engine holds "
                f"({self.kv_capacity_tokens} tokens beside the weights)"
            )
        self.waiting.append(request)

    @property
    def idle(self) -> bool:
        return not self.waiting and not self.running

    def _admit(self) -> None:
        cfg = self.config
        while self.waiting and len(self.running) < cfg.max_running:
            head = self.waiting[0]
            need = head.prompt_tokens + head.output_tokens
            if self._reserved + need > self.kv_capacity_tokens:
                break
            self._reserved += need
            self.running.append(self.waiting.popleft())

    def _plan(self) -> tuple[list[Request], list[tuple[Request, int]]]:
        """The step's decodes and prompt chunks under the policy."""
        budget = self.config.token_budget
        prefilling = [r for r in self.running if r.read < r.prompt_tokens]
        decodes = [r for r in self.running if r.decoding]
        if not self.config.chunked_prefill:
            if prefilling:
                chunks, used = [], 0
                for r in prefilling:
                    left = r.prompt_tokens - r.read
                    if chunks and used + left > budget:
                        break
                    chunks.append((r, left))
                    used += left
                return [], chunks
            return decodes, []
        decodes = decodes[:budget]
        budget -= len(decodes)
        chunks = []
        for r in prefilling:
            if budget <= 0:
                break
            take = min(r.prompt_tokens - r.read, budget)
            chunks.append((r, take))
            budget -= take
        return decodes, chunks

    def step(self, now_s: float, ttft_overhead_s: float = 0.0) -> StepResult:
        """Admit, plan and cost one step starting at ``now_s``; advance its requests."""
        self._admit()
        decodes, chunks = self._plan()
        model = self.model
        images = sum(r.image_tokens for r in decodes)
        duration = step_s(
            model,
            [r.context for r in decodes],
            [(p, r.read) for r, p in chunks],
            self.per_request_s,
            images * model.card.cross_kv_bytes_per_vision_token if images else 0.0,
        ) + sum(image_prefill_s(model, r.image_tokens) for r, _ in chunks if r.read == 0)
        end_s = now_s + duration
        result = StepResult(
            duration,
            batch=len(decodes) + len(chunks),
            tokens=len(decodes) + sum(p for _, p in chunks),
        )
        for r in decodes:
            r.generated += 1
        for r, p in chunks:
            r.read += p
            if r.read == r.prompt_tokens:
                r.generated = 1
                r.first_token_s = end_s + ttft_overhead_s
                result.first_tokens.append(r)
        for r in [*decodes, *(r for r, _ in chunks)]:
            if r.generated >= r.output_tokens and r.read == r.prompt_tokens:
                r.done_s = end_s + ttft_overhead_s
                result.finished.append(r)
        for r in result.finished:
            self.running.remove(r)
            self._reserved -= r.prompt_tokens + r.output_tokens
        return result


def static_batch_s(
    model: InferenceCostModel,
    batch: int,
    prompt_tokens: int,
    output_tokens: int,
    config: SchedulerConfig | None = None,
    per_request_s: float = 0.0,
) -> float:
    """Wall time of ``batch`` identical requests submitted together (an offline
    ``LLM.generate`` benchmark): the engine's steps until the last one finishes."""
    engine = BatchEngine(model, config, per_request_s)
    for i in range(batch):
        engine.add(Request(i, prompt_tokens, output_tokens))
    now = 0.0
    while not engine.idle:
        now += engine.step(now).duration_s
    return now
