"""Edge serving of a framework's language models: placement, memory, cost per request.

Every model a framework uses is resident on the edge GPUs at once (weights sharded over its
tensor-parallel group). The memory check adds the weights of all deployed models and fails
with the sizes when they do not fit. A request's duration comes from the roofline model
(:mod:`gocfdr_des.compute.inference`), from a measured profile (``fdr.serving.measured``),
or, for an API-served model, from its latency distribution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gocfdr_des.compute.calibration import calibrate_group, card_family, group_for
from gocfdr_des.compute.cards import ApiModelCard, ModelCard, hardware_card, model_card
from gocfdr_des.compute.inference import (
    Efficiency,
    InferenceCostModel,
    InferenceTiming,
    smallest_tp,
    vision_tokens,
)
from gocfdr_des.compute.tokens import TokenCounter
from gocfdr_des.dists import LogNormal
from gocfdr_des.errors import ScenarioError
from gocfdr_des.scenario.base import cost_distribution
from gocfdr_des.scenario.fdr_schema import FdrConfig


@dataclass(frozen=True)
class InferenceCall:
    """One request: which model, the prompt and expected output texts, attached images."""

    role: str  # e.g. "recovery", "check", "constraints", "replan"
    model: str
    prompt: str
    output: str
    images: int = 0


@dataclass(frozen=True)
class CallCost:
    """A request's cost: a fixed timing (model or measured TTFT/TPOT) or a distribution."""

    call: InferenceCall
    gpus: int
    prompt_tokens: int
    output_tokens: int
    image_tokens: int
    timing: InferenceTiming | None
    distribution: object | None = None  # measured latency or API service
    remote: bool = False  # API-served: takes no edge GPU
    # the roofline model of a modelled local request (None: measured or API): continuous
    # batching steps it with the other requests of its model
    model: InferenceCostModel | None = None

    @property
    def mean_s(self) -> float:
        if self.timing is not None:
            return self.timing.total_s
        return float(self.distribution.mean)  # type: ignore[union-attr]

    def sample_s(self, rng: np.random.Generator) -> float:
        if self.timing is not None:
            return self.timing.total_s
        return float(self.distribution.sample(rng))  # type: ignore[union-attr]


class EdgeServing:
    """The deployed models of one framework on ``serving.gpus`` x ``serving.hardware``."""

    def __init__(self, fdr: FdrConfig, models: list[str], image_size_px: tuple[int, int]):
        serving = fdr.serving
        self.config = serving
        self.hardware = hardware_card(serving.hardware, path="fdr.serving.hardware")
        self.tokens = TokenCounter(fdr.tokens.chars_per_token, fdr.tokens.tokenizer)
        self.image_size_px = image_size_px
        #: model -> calibration group its efficiencies come from ("" for explicit numbers)
        self.groups: dict[str, str] = {}
        for name in serving.tensor_parallel:
            model_card(name, path=f"fdr.serving.tensor_parallel.{name}")
        for name in serving.measured:
            model_card(name, path=f"fdr.serving.measured.{name}")
        self.models: dict[str, InferenceCostModel] = {}
        self.api: dict[str, ApiModelCard] = {}
        for name in dict.fromkeys(models):
            self._deploy(name)
        self._check_total_memory()

    def _deploy(self, name: str) -> None:
        card = model_card(name, path="fdr")
        if isinstance(card, ApiModelCard):
            self.api[name] = card
            return
        path = f"fdr.serving.tensor_parallel.{name}"
        tp = self.config.tensor_parallel.get(name) or smallest_tp(
            card,
            self.hardware,
            self.config.gpus,
            memory_usable_fraction=self.config.memory_usable_fraction,
            path=path,
        )
        if tp > self.config.gpus:
            raise ScenarioError(
                f"tensor-parallel degree {tp} of {name!r} exceeds the edge's "
                f"{self.config.gpus} GPUs",
                path=path,
            )
        self.models[name] = InferenceCostModel(
            card,
            self.hardware,
            tp=tp,
            efficiency=self._efficiency(name, card),
            batch=self.config.batch,
            memory_usable_fraction=self.config.memory_usable_fraction,
            path=path,
        )

    def _efficiency(self, name: str, card: ModelCard) -> Efficiency:
        """``calibrated``: the group of the model's family on the stack; a group name: that
        group; else the scenario's numbers; times the family's ``efficiency_scale``."""
        chosen = self.config.efficiency
        family = card_family(card)
        if isinstance(chosen, str):
            group = chosen
            if chosen == "calibrated":
                group = group_for(family, self.config.stack)
            self.groups[name] = group
            base = calibrate_group(group).efficiency
        else:
            self.groups[name] = ""
            base = Efficiency(
                chosen.compute, chosen.bandwidth, chosen.ttft_overhead_s, chosen.decode_overhead_s
            )
        scale = getattr(self.config.efficiency_scale, family)
        factors = (scale.compute, scale.bandwidth, scale.ttft_overhead, scale.decode_overhead)
        if factors == (1.0, 1.0, 1.0, 1.0):
            return base
        return Efficiency(
            min(base.compute * scale.compute, 1.0),
            min(base.bandwidth * scale.bandwidth, 1.0),
            base.ttft_overhead_s * scale.ttft_overhead,
            base.decode_overhead_s * scale.decode_overhead,
        )

    def _check_total_memory(self) -> None:
        need = sum(m.card.weight_bytes for m in self.models.values())
        have = self.config.gpus * self.hardware.memory_bytes * self.config.memory_usable_fraction
        if need > have:
            listing = ", ".join(
                f"{n} {m.card.weight_bytes / 1e9:.1f} GB" for n, m in self.models.items()
            )
            raise ScenarioError(
                f"the deployed models need {need / 1e9:.1f} GB of weights ({listing}) but "
                f"{self.config.gpus} x {self.hardware.name} hold {have / 1e9:.1f} GB",
                path="fdr.serving",
            )

    def tp(self, name: str) -> int:
        return self.models[name].tp if name in self.models else 0

    def card(self, name: str) -> ModelCard | ApiModelCard:
        return self.models[name].card if name in self.models else self.api[name]

    def cost(self, call: InferenceCall) -> CallCost:
        """Tokens of the call's texts and the request's duration."""
        prompt = self.tokens.count(call.prompt)
        output = self.tokens.count(call.output)
        if call.model in self.api:
            card = self.api[call.model]
            ttft = LogNormal(card.ttft_mean_s, card.ttft_std_s)
            return CallCost(
                call, 0, prompt, output, 0, None, _ApiLatency(ttft, card, output), remote=True
            )
        model = self.models[call.model]
        images = 0
        if call.images:
            images = call.images * vision_tokens(model.card, *self.image_size_px)
        measured = self.config.measured.get(call.model)
        if measured is not None and measured.latency is not None:
            return CallCost(
                call, model.tp, prompt, output, images, None, cost_distribution(measured.latency)
            )
        if measured is not None:
            assert measured.ttft_s is not None and measured.tpot_s is not None
            timing = InferenceTiming(prompt, images, output, measured.ttft_s, measured.tpot_s)
        else:
            timing = model.timing(prompt, output, images, path=f"fdr ({call.role} request)")
            return CallCost(call, model.tp, prompt, output, images, timing, model=model)
        return CallCost(call, model.tp, prompt, output, images, timing)


class _ApiLatency:
    """A remote model's latency: lognormal TTFT plus output tokens at a lognormal rate."""

    def __init__(self, ttft: LogNormal, card: ApiModelCard, output_tokens: int):
        self.ttft = ttft
        self.rate = LogNormal(card.output_tokens_per_s_mean, card.output_tokens_per_s_std)
        self.output_tokens = output_tokens

    @property
    def mean(self) -> float:
        # E[1/rate] of a lognormal: exp(-mu + sigma^2/2)
        inv_rate = float(np.exp(-self.rate.log_mu + self.rate.log_sigma**2 / 2))
        return self.ttft.mean + self.output_tokens * inv_rate

    def sample(self, rng: np.random.Generator) -> float:
        return float(self.ttft.sample(rng)) + self.output_tokens / float(self.rate.sample(rng))

    def __repr__(self) -> str:
        return f"ApiLatency(ttft={self.ttft!r}, rate={self.rate!r}, tokens={self.output_tokens})"
