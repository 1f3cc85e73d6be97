"""The recovery SLM on CTranslate2: the greedy answers of :func:`.student.generate`, several
times faster on one CPU core.

Why CTranslate2 is the default engine: it installs from PyPI as a wheel (no compile),
converts a transformers Llama in seconds, and runs int8 or float32 GEMMs with a KV cache in
C++ (oneDNN/ruy on x86 and Arm), with a prefill several times faster than llama.cpp's.
llama.cpp (:mod:`.llama_engine`, a source build) decodes faster on the wheel's 4-bit GGUF;
ONNX Runtime needs an exported graph with its own KV-cache plumbing. ``gocfdr bench --only
slm`` sets the engines side by side.

The model: the LoRA adapter merged into the base weights (``merge_and_unload``), written as
a transformers folder in a private temporary folder, converted there and loaded; nothing
stays on disk.

Constrained decoding stays exact: CTranslate2 has no logits hook, so CTranslate2's own
greedy tokens are checked one by one against the command's grammar (xgrammar's matcher).
Where the grammar admits the greedy token it is the grammar-masked argmax too; at the first
token it refuses, that step's scores over the whole vocabulary (``return_logits_vocab``) are
masked with the grammar's bitmask, the best admitted token is taken, and decoding resumes
after it (one more prefill per refusal; the fine-tuned model's answers rarely need one).
"""

from __future__ import annotations

import copy
import json
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gocfdr_des.slm.student import Generation, chat_prompt, json_closed

__all__ = ["COMPUTE_TYPES", "ENGINES", "Ct2Student", "convert", "load_ct2_student"]

COMPUTE_TYPES = ("int8", "int8_float32", "float32")
"""CTranslate2 compute types this CPU path offers (weights int8 or float32)."""

ENGINES = ("transformers", "ct2-float32", "ct2-int8", "llama-cpp")
"""Where an evaluation's answers are generated: transformers (PyTorch float32),
CTranslate2 at float32 or int8, or llama.cpp on the Q4_1 GGUF with the adapter as a GGUF
LoRA (:mod:`.llama_engine`, when installed); greedy everywhere, constrained decoding exact
on each."""


def _write_merged(model, tokenizer, folder: Path) -> None:
    """Write ``model`` (a PEFT model: its LoRA merged into a copy of the weights, ``model``
    itself stays as it is) as a plain transformers Llama folder with ``tokenizer``."""
    from transformers import LlamaForCausalLM

    merged = copy.deepcopy(model).merge_and_unload() if hasattr(model, "peft_config") else model
    config = merged.config
    if hasattr(config, "quantization_config"):  # the GGUF load's marker, not a real scheme
        del config.quantization_config
    plain = LlamaForCausalLM(config)
    plain.load_state_dict(merged.state_dict())
    plain.save_pretrained(folder)
    tokenizer.save_pretrained(folder)


def _name_special_tokens(folder: Path, tokenizer) -> None:
    """CTranslate2 needs a text for BOS, EOS and UNK; a tokenizer without one of them gets
    its EOS there (a token the decoder never needs to produce or look up)."""
    path = folder / "config.json"
    config = json.loads(path.read_text())
    for key in ("bos_token", "eos_token", "unk_token"):
        if config.get(key) is None:
            config[key] = tokenizer.eos_token
    path.write_text(json.dumps(config))


def convert(model, tokenizer, compute_type: str = "int8", threads: int = 1) -> Ct2Student:
    """``model`` (a transformers Llama, with or without a PEFT adapter) as a CTranslate2
    generator of ``compute_type`` on ``threads`` CPU threads; the converted files live in a
    private temporary folder only while they are loaded."""
    import ctranslate2
    from ctranslate2.converters import TransformersConverter

    if compute_type not in COMPUTE_TYPES:
        raise ValueError(f"compute type {compute_type!r}: expected one of {COMPUTE_TYPES}")
    with tempfile.TemporaryDirectory(prefix="gocfdr-ct2-") as scratch:
        hf, ct2 = Path(scratch, "hf"), Path(scratch, "ct2")
        _write_merged(model, tokenizer, hf)
        TransformersConverter(str(hf)).convert(str(ct2), quantization=compute_type)
        _name_special_tokens(ct2, tokenizer)
        generator = ctranslate2.Generator(
            str(ct2), device="cpu", compute_type=compute_type, intra_threads=threads
        )
    return Ct2Student(generator, tokenizer, compute_type, int(model.config.vocab_size))


def load_ct2_student(
    adapter: Path | None, compute_type: str = "int8", threads: int = 1
) -> Ct2Student:
    """SmolLM2-135M-Instruct with ``adapter`` (None: the base model) on CTranslate2."""
    from gocfdr_des.slm.student import load_student

    model, tokenizer = load_student(adapter)
    return convert(model, tokenizer, compute_type, threads)


@dataclass
class Ct2Student:
    """A converted student: :meth:`generate` answers like :func:`.student.generate`."""

    generator: Any
    tokenizer: Any
    compute_type: str
    vocab_size: int

    def _prompt_ids(self, prompt: str) -> list[int]:
        text = chat_prompt(self.tokenizer, prompt)
        return list(self.tokenizer(text, add_special_tokens=False)["input_ids"])

    def _greedy(
        self, ids: list[int], budget: int, accept, *, logits: bool = False
    ) -> tuple[list[int], Any]:
        """CTranslate2's greedy continuation of ``ids``: at most ``budget`` tokens, up to
        EOS, a closed JSON object or the first token ``accept`` refuses. Returns the
        accepted tokens and, for a refusal, the scores of the refused step over the whole
        vocabulary (``logits=True``; else None). The stop is CTranslate2's step callback,
        so no decoding thread outlives the call."""
        eos, decode = self.tokenizer.eos_token_id, self.tokenizer.decode
        new: list[int] = []
        refused = [False]

        # The callback runs on CTranslate2's worker thread and may be released there last:
        # it must hold no reference to the generator, or the generator could be destroyed
        # on its own thread (std::system_error "Resource deadlock avoided").
        def step(result) -> bool:
            if not accept(result.token_id):
                refused[0] = True
                return True
            new.append(result.token_id)
            return result.token_id == eos or json_closed(decode(new))

        (result,) = self.generator.generate_batch(
            [self.tokenizer.convert_ids_to_tokens(ids)],
            max_length=budget,
            beam_size=1,
            sampling_topk=1,
            end_token=[eos],
            include_prompt_in_result=False,
            return_logits_vocab=logits,
            callback=step,
        )
        return new, (result.logits[0][-1] if refused[0] and logits else None)

    @staticmethod
    def _best_admitted(scores_vocab: Any, matcher) -> int:
        """The highest-scoring token of one step's scores among those the grammar admits."""
        import numpy as np
        import torch
        import xgrammar as xgr

        scores = torch.from_numpy(np.array(scores_vocab, dtype=np.float32).reshape(1, -1))
        bitmask = xgr.allocate_token_bitmask(1, scores.shape[-1])
        matcher.fill_next_token_bitmask(bitmask)
        xgr.apply_token_bitmask_inplace(scores, bitmask)
        return int(scores[0].argmax())

    def generate(
        self, prompt: str, *, max_new_tokens: int = 160, grammar: Any = None
    ) -> Generation:
        """Greedy answer to ``prompt``; ``grammar`` (an xgrammar compiled grammar, see
        :meth:`.decoding.SchemaConstraint.compiled`) constrains it exactly."""
        ids = self._prompt_ids(prompt)
        start = time.perf_counter()
        if grammar is None:
            new, _ = self._greedy(ids, max_new_tokens, lambda token: True)
        else:
            new = self._constrained(ids, max_new_tokens, grammar)
        wall_s = time.perf_counter() - start
        text = self.tokenizer.decode(new, skip_special_tokens=True)
        return Generation(text, len(new), wall_s)

    def _constrained(self, ids: list[int], max_new_tokens: int, grammar: Any) -> list[int]:
        import xgrammar as xgr

        matcher = xgr.GrammarMatcher(grammar)
        eos = self.tokenizer.eos_token_id
        new: list[int] = []
        while len(new) < max_new_tokens:
            budget = max_new_tokens - len(new)
            more, scores = self._greedy(ids + new, budget, matcher.accept_token, logits=True)
            new += more
            if scores is None:
                break
            token = self._best_admitted(scores, matcher)
            matcher.accept_token(token)
            new.append(token)
            if token == eos or json_closed(self.tokenizer.decode(new)):
                break
        return new
