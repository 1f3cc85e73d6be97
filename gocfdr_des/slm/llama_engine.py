"""The recovery SLM on llama.cpp: the wheel's Q4_1 GGUF with the LoRA adapter as a GGUF.

``llama-cpp-python`` is a source build (``make setup-llama``, a few minutes with cmake and
g++; pinned in ``requirements/llama.txt``), so it is optional: :func:`llama_available`
says whether it is installed. The adapter is rewritten as a llama.cpp LoRA GGUF
(:mod:`.gguf_lora`) in a private temporary folder, loaded with the base model (llama.cpp
reads it at load; nothing stays on disk) and applied at run time with peft's scale
``alpha / r``. The base weights are the same Q4_1 blocks transformers dequantizes, but
llama.cpp multiplies them in 4 bits against 8-bit activations, so an answer can differ
where two tokens' scores are close; ``gocfdr bench --only slm`` and ``gocfdr slm eval
--engine llama-cpp`` count the answers equal to the transformers path's.

Why llama.cpp for speed: decoding one token streams every weight once, and on one core the
4.5-bit blocks (about 85 MB) stream in about half the time of CTranslate2's int8 weights
(135 MB); its prefill is the slower one (see ``reports/BENCHMARKS.md``).

Greedy everywhere (``top_k = 1``, temperature 0, no repetition penalty); constrained
decoding masks every step's logits with the command grammar's bitmask (xgrammar's matcher),
so the greedy token is the best admitted one, as with transformers' logits processor.
"""

from __future__ import annotations

import importlib.util
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gocfdr_des.slm.student import Generation, chat_prompt, json_closed

__all__ = ["INSTALL_HINT", "LlamaStudent", "llama_available", "load_llama_student"]

INSTALL_HINT = "install it with `make setup-llama` (a source build of a few minutes)"
"""What to do when llama-cpp-python is missing."""
CONTEXT_TOKENS = 2048
"""llama.cpp's context: the longest prompt plus answer of the recovery prompts fits."""


def llama_available() -> bool:
    """Whether ``llama-cpp-python`` is installed."""
    return importlib.util.find_spec("llama_cpp") is not None


def load_llama_student(adapter: Path | None, threads: int = 1) -> LlamaStudent:
    """SmolLM2-135M-Instruct's GGUF with ``adapter`` (None: the base model) on llama.cpp."""
    if not llama_available():
        raise RuntimeError(f"llama-cpp-python is not installed; {INSTALL_HINT}")
    from llama_cpp import Llama

    from gocfdr_des.slm.gguf_lora import write_gguf_lora
    from gocfdr_des.slm.student import load_tokenizer, require_gguf

    gguf_path = require_gguf(None)
    tokenizer = load_tokenizer(gguf_path)
    options: dict[str, Any] = {
        "n_ctx": CONTEXT_TOKENS,
        "n_threads": threads,
        "n_threads_batch": threads,
        "n_batch": 512,
        "verbose": False,
    }
    with tempfile.TemporaryDirectory(prefix="gocfdr-lora-") as tmp:
        if adapter is not None:
            config = _attention_heads(gguf_path)
            lora = write_gguf_lora(adapter, Path(tmp) / "adapter.gguf", *config)
            options.update(lora_path=str(lora), lora_scale=1.0)
        llm = Llama(str(gguf_path), **options)
    return LlamaStudent(llm, tokenizer, int(llm.n_vocab()))


def _attention_heads(gguf_path: Path) -> tuple[int, int]:
    """(query heads, key/value heads) of the base GGUF's llama metadata."""
    import gguf

    fields = gguf.GGUFReader(str(gguf_path)).fields
    heads = int(fields["llama.attention.head_count"].contents())
    return heads, int(fields["llama.attention.head_count_kv"].contents())


@dataclass
class LlamaStudent:
    """A loaded llama.cpp student: :meth:`generate` answers like :func:`.student.generate`."""

    llm: Any
    tokenizer: Any
    vocab_size: int

    def generate(
        self, prompt: str, *, max_new_tokens: int = 160, grammar: Any = None
    ) -> Generation:
        """Greedy answer to ``prompt``; ``grammar`` (an xgrammar compiled grammar, see
        :meth:`.decoding.SchemaConstraint.compiled`) constrains it exactly."""
        tok = self.tokenizer
        ids = tok(chat_prompt(tok, prompt), add_special_tokens=False)["input_ids"]
        matcher, processors = self._constraint(grammar)
        eos = self.llm.token_eos()
        new: list[int] = []
        self.llm.reset()  # no prefix reuse between prompts: every prompt is prefilled in full
        start = time.perf_counter()
        for token in self.llm.generate(
            ids, top_k=1, top_p=1.0, temp=0.0, repeat_penalty=1.0, reset=True,
            logits_processor=processors,
        ):  # fmt: skip
            new.append(int(token))
            if matcher is not None:
                matcher.accept_token(int(token))
            if token == eos or len(new) >= max_new_tokens or json_closed(tok.decode(new)):
                break
        wall_s = time.perf_counter() - start
        return Generation(tok.decode(new, skip_special_tokens=True), len(new), wall_s)

    def _constraint(self, grammar: Any):
        """xgrammar's matcher and the logits processor that masks each step, or Nones."""
        if grammar is None:
            return None, None
        import numpy as np
        import torch
        import xgrammar as xgr
        from llama_cpp import LogitsProcessorList

        matcher = xgr.GrammarMatcher(grammar)
        bitmask = xgr.allocate_token_bitmask(1, self.vocab_size)

        def mask(input_ids: np.ndarray, scores: np.ndarray) -> np.ndarray:
            matcher.fill_next_token_bitmask(bitmask)
            logits = torch.from_numpy(np.ascontiguousarray(scores, dtype=np.float32))
            xgr.apply_token_bitmask_inplace(logits.view(1, -1), bitmask)
            return logits.numpy()

        return matcher, LogitsProcessorList([mask])
