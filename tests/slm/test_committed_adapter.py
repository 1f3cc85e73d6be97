"""The committed LoRA adapter (models/slm) reproduces its model card's validity on held-out
prompts: free decoding, schema validity of the answer (parses and fits the scene's schema),
on the in-loop engine (CTranslate2 int8), whose answers also match the committed ones
(``eval_answers.jsonl``: CTranslate2 int8 on the machine that made the adapter); and the
adapter on llama.cpp gives those answers too; the wheel's GGUF row layout; and the shipped
scenarios with the model in the loop reproduce their committed reports (the check of
tests/scenarios/test_catalogue.py). They share one file, so one process loads the base
model once for all of them (about 27 s, then 13 s for each CTranslate2 conversion)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from committed_reports import MODEL_IN_LOOP, check_reproduces

from gocfdr_des.slm.eval_report import wilson_interval
from gocfdr_des.slm.gguf_lora import PEFT_TO_GGUF, rope_rows

ADAPTER = Path(__file__).resolve().parents[2] / "models" / "slm"
PROMPTS = 8
"""Held-out prompts decoded (about 1.5 s each on one thread). The run must reach 6 of 8
schema-valid answers for its Wilson interval to meet the card's (96 of 100); the full
held-out evaluation is ``gocfdr slm eval`` (models/slm/EVAL_test.md)."""
SAME_AS_COMMITTED = 7
"""Of the 8 answers, at least this many equal the committed answers: int8 kernels differ
between CPUs, so a near-tie may flip."""
LABEL = "distilled"
"""The committed adapter's label in its evaluation."""


@pytest.mark.slow
def test_committed_adapter_reaches_its_card_validity(smollm2_gguf):
    pytest.importorskip("transformers")
    pytest.importorskip("peft")
    pytest.importorskip("ctranslate2")
    import jsonschema

    from gocfdr_des.results.store import read_jsonl
    from gocfdr_des.slm.evaluate import REFERENCE_LABEL, test_prompts
    from gocfdr_des.slm.execution import task_schema

    card = json.loads((ADAPTER / "eval_test.json").read_text())
    stated = card["results"][LABEL]["schema_valid"]
    card_lo, _ = wilson_interval(stated["k"], card["results"][LABEL]["n"])
    rows = test_prompts(ADAPTER / "data", PROMPTS)
    from gocfdr_des.slm.registry import in_loop_student

    # the in-loop engine's own load (CTranslate2 int8), shared with the scenario check below
    engine = in_loop_student(str(ADAPTER), "ct2-int8")
    reference = {
        (a["task"], a["replication"]): a["text"]
        for a in read_jsonl(ADAPTER / "eval_answers.jsonl")
        if a["variant"] == REFERENCE_LABEL
    }

    valid = same = 0
    for row in rows:
        text = engine.generate(row["instruction"], max_new_tokens=96).text
        same += text == reference[(row["task"], row["replication"])]
        try:
            start = text.index("{")
            value, _ = json.JSONDecoder().raw_decode(text[start:])
            jsonschema.validate(value, task_schema(row["task"]))
            valid += 1
        except (ValueError, jsonschema.ValidationError):
            pass
    _, hi = wilson_interval(valid, len(rows))
    # the margin: the two 95 % Wilson intervals (the card's and this run's) overlap, i.e. this
    # run is not significantly below the card; doing better than the card passes
    assert hi >= card_lo, (
        f"{valid}/{len(rows)} schema-valid; the card: {stated['k']}/{card['results'][LABEL]['n']}"
    )
    assert same >= SAME_AS_COMMITTED, f"{same}/{len(rows)} answers equal the committed ones"


LLAMA_PROMPTS = 6
"""Held-out prompts decoded on llama.cpp (about 1 s each on one thread)."""
LLAMA_SAME = 4
"""Of them, at least this many equal the committed (CTranslate2 int8) answers: llama.cpp
multiplies the Q4_1 blocks against 8-bit activations, so near-ties may flip."""


@pytest.mark.slow
def test_llama_cpp_with_the_adapter_as_gguf_gives_the_committed_answers(smollm2_gguf):
    """The adapter rewritten as a llama.cpp LoRA gives the committed answers, free and
    constrained, when llama-cpp-python is installed (``make setup-llama``)."""
    pytest.importorskip("llama_cpp")
    from gocfdr_des.results.store import read_jsonl
    from gocfdr_des.slm.decoding import SchemaConstraint
    from gocfdr_des.slm.evaluate import REFERENCE_LABEL, test_prompts
    from gocfdr_des.slm.execution import task_schema
    from gocfdr_des.slm.llama_engine import load_llama_student

    reference = {
        (a["variant"], a["task"], a["replication"]): a["text"]
        for a in read_jsonl(ADAPTER / "eval_answers.jsonl")
    }
    engine = load_llama_student(ADAPTER, threads=1)
    constraint = SchemaConstraint(engine.tokenizer, vocab_size=engine.vocab_size)
    same = {"": 0, "+constrained": 0}
    for row in test_prompts(ADAPTER / "data", LLAMA_PROMPTS):
        for suffix, grammar in (("", None), ("+constrained", task_schema(row["task"]))):
            compiled = constraint.compiled(grammar) if grammar is not None else None
            text = engine.generate(row["instruction"], max_new_tokens=96, grammar=compiled).text
            same[suffix] += (
                text == reference[(REFERENCE_LABEL + suffix, row["task"], row["replication"])]
            )
    assert min(same.values()) >= LLAMA_SAME, same


@pytest.mark.slow
def test_rope_rows_is_the_q_and_k_layout_of_the_wheels_gguf(smollm2_gguf) -> None:
    """Transformers undoes the GGUF's rotary row order when it loads the model; reordering
    its q and k weights with :func:`rope_rows` gives the file's tensors back exactly."""
    pytest.importorskip("transformers")
    from gocfdr_des.slm.student import load_base

    gguf = pytest.importorskip("gguf")
    path = smollm2_gguf
    model, _ = load_base(path)
    fields = gguf.GGUFReader(str(path))
    stored = {t.name: t for t in fields.tensors}
    heads = int(fields.fields["llama.attention.head_count"].contents())
    kv_heads = int(fields.fields["llama.attention.head_count_kv"].contents())
    layer = 7
    for module, module_heads in (("q_proj", heads), ("k_proj", kv_heads), ("v_proj", None)):
        tensor = stored[f"blk.{layer}.{PEFT_TO_GGUF[module]}.weight"]
        in_file = gguf.quants.dequantize(tensor.data, tensor.tensor_type)
        in_file = in_file.reshape(tuple(int(n) for n in tensor.shape[::-1]))
        loaded = getattr(model.model.layers[layer].self_attn, module).weight.detach().numpy()
        expected = rope_rows(loaded, module_heads) if module_heads else loaded
        np.testing.assert_array_equal(expected, in_file)


@pytest.mark.repro
@pytest.mark.parametrize("path", sorted(MODEL_IN_LOOP), ids=lambda p: p.stem)
def test_model_in_loop_scenario_reproduces_its_committed_report(path, tmp_path) -> None:
    check_reproduces(path, tmp_path)


def test_every_model_in_loop_scenario_is_checked() -> None:
    assert {p.stem for p in MODEL_IN_LOOP} == {"cosim_task_level_slm"}
