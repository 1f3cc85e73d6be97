"""A peft LoRA adapter rewritten as a llama.cpp GGUF adapter.

llama.cpp applies a LoRA adapter at run time from a GGUF file of ``general.type`` "adapter"
(``adapter.type`` "lora", ``adapter.lora.alpha``) whose tensors are named after the base
model's: ``blk.<i>.attn_q.weight.lora_a`` and ``.lora_b`` for ``q_proj``, and so on. With
peft's ``lora_A`` of shape (r, in) and ``lora_B`` of shape (out, r) stored as they are (GGUF
lists the dimensions fastest first, so ``lora_a`` has ``ne = [in, r]`` and ``lora_b``
``ne = [r, out]``), the update is ``(alpha / r) B A`` as in peft.

The llama architecture's GGUF stores ``attn_q`` and ``attn_k`` with their output rows
reordered for llama.cpp's rotary embedding: within each head the two interleaved halves of
the rows are made contiguous (:func:`rope_rows`, the inverse of what transformers undoes
when it loads the GGUF). A LoRA update of q or k must have its rows in that order, so
``lora_b`` of q and k is reordered the same way; v is stored as it is.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

__all__ = ["PEFT_TO_GGUF", "rope_rows", "write_gguf_lora"]

PEFT_TO_GGUF = {"q_proj": "attn_q", "k_proj": "attn_k", "v_proj": "attn_v", "o_proj": "attn_output"}
"""peft's attention module names -> the GGUF tensor names of the llama architecture."""
_KEY = re.compile(r"layers\.(\d+)\.self_attn\.(\w+)\.lora_([AB])\.weight$")


def rope_rows(weight: np.ndarray, heads: int) -> np.ndarray:
    """``weight`` (out, ...) with each head's rows reordered as the llama GGUF stores q and k:
    rows (h, 2, d/2) become (h, d/2, 2), for ``heads`` heads of ``out / heads`` rows."""
    out = weight.shape[0]
    if out % (2 * heads):
        raise ValueError(f"{out} rows do not split into {heads} heads of an even size")
    grouped = weight.reshape(heads, 2, out // heads // 2, *weight.shape[1:])
    return grouped.swapaxes(1, 2).reshape(weight.shape)


def _adapter_tensors(adapter: Path) -> dict[tuple[int, str, str], np.ndarray]:
    """(layer, peft module, "A" or "B") -> float32 weight of the adapter folder."""
    from safetensors.numpy import load_file

    tensors = {}
    for key, value in load_file(adapter / "adapter_model.safetensors").items():
        match = _KEY.search(key)
        if match is None:
            raise ValueError(f"{adapter}: tensor {key[:80]!r} is not an attention LoRA weight")
        layer, module, part = match.groups()
        if module not in PEFT_TO_GGUF:
            raise ValueError(f"{adapter}: module {module!r} has no llama.cpp tensor")
        tensors[(int(layer), module, part)] = value.astype(np.float32)
    return tensors


def write_gguf_lora(adapter: Path, out: Path, heads: int, kv_heads: int) -> Path:
    """Write the peft adapter folder ``adapter`` as the llama.cpp LoRA GGUF ``out`` for a
    llama model of ``heads`` query heads and ``kv_heads`` key/value heads."""
    import gguf

    config = json.loads((adapter / "adapter_config.json").read_text())
    alpha, rank = float(config["lora_alpha"]), int(config["r"])
    tensors = _adapter_tensors(adapter)
    writer = gguf.GGUFWriter(str(out), "llama")
    writer.add_type(gguf.GGUFType.ADAPTER)
    writer.add_string(gguf.Keys.Adapter.TYPE, "lora")
    writer.add_float32(gguf.Keys.Adapter.LORA_ALPHA, alpha)
    row_heads = {"q_proj": heads, "k_proj": kv_heads}
    for layer, module, part in sorted(tensors):
        weight = tensors[(layer, module, part)]
        if weight.shape[0 if part == "A" else 1] != rank:
            raise ValueError(f"{adapter}: layer {layer} {module} is not of rank {rank}")
        if part == "B" and module in row_heads:
            weight = rope_rows(weight, row_heads[module])
        name = f"blk.{layer}.{PEFT_TO_GGUF[module]}.weight.lora_{part.lower()}"
        writer.add_tensor(name, np.ascontiguousarray(weight))
    writer.write_header_to_file()
    writer.write_kv_data_to_file()
    writer.write_tensors_to_file()
    writer.close()
    return out
