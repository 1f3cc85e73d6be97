"""The recovery SLM's inference engines side by side: transformers (PyTorch), CTranslate2 at
float32 and int8, and llama.cpp on the wheel's Q4_1 GGUF with the adapter as a GGUF LoRA
when ``llama-cpp-python`` is installed (:mod:`gocfdr_des.slm.llama_engine`). Each answers
the same held-out prompts greedily on the same number of threads; the table gives
end-to-end and decode-only tokens/s and how many answers equal the transformers path's."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from gocfdr_des.slm.student import Generation


@dataclass(frozen=True)
class EngineRun:
    """One engine over the prompts: the answers, and the first token's latency per prompt."""

    name: str
    answers: list[Generation]
    first_token_s: list[float]

    def tokens_per_s(self) -> float:
        """Generated tokens over wall time, the prompt's prefill included."""
        return sum(a.tokens for a in self.answers) / sum(a.wall_s for a in self.answers)

    def decode_tokens_per_s(self) -> float:
        """Tokens after the first over the time after the first token (the decode rate)."""
        tokens = sum(a.tokens - 1 for a in self.answers)
        wall = sum(a.wall_s - f for a, f in zip(self.answers, self.first_token_s, strict=True))
        return tokens / wall if wall > 0 else float("nan")


def run_engine(
    name: str, answer: Callable[[str, int], Generation], prompts: list[str]
) -> EngineRun:
    """``answer(prompt, max_new_tokens)`` on every prompt: once with one new token (the
    first token's latency: tokenizing and prefill), once in full."""
    answer(prompts[0], 4)  # warm-up: allocations, thread pools
    first = [answer(p, 1).wall_s for p in prompts]
    return EngineRun(name, [answer(p, 96) for p in prompts], first)
