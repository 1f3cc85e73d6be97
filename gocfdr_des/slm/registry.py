"""The fine-tuned recovery SLMs a scenario can name as ``fdr.goc.task_model``.

A name here is also a model card of :mod:`gocfdr_des.compute` (``models.yaml``), so the edge
time charged for a round stays the inference cost model of the scenario's hardware; the
adapter folder holds the committed LoRA adapter (``models/slm``, see its MODEL_CARD.md).
When a co-simulated GoC point names one, :func:`model_strategy` makes the episode's
recovery run the model (:class:`~gocfdr_des.slm.recovery.ModelRecovery`); the model is
loaded once per process.
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path
from typing import Any

from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.vocabulary import framework_named

__all__ = [
    "ENGINE_ENV",
    "FINE_TUNED",
    "IN_LOOP_ENGINES",
    "adapter_dir",
    "in_loop_engine",
    "model_strategy",
    "slm_commander",
]

REPO_ROOT = Path(__file__).resolve().parents[2]
FINE_TUNED: dict[str, Path] = {"smollm2-135m-recovery": REPO_ROOT / "models" / "slm"}
"""Model name -> LoRA adapter folder (on SmolLM2-135M-Instruct)."""


def adapter_dir(name: str) -> Path | None:
    """The adapter of ``name``, or None when it names no fine-tuned SLM."""
    return FINE_TUNED.get(name)


THREADS_ENV = "GOCFDR_SLM_THREADS"
"""CPU threads of the model in the loop (unset: 1, the benchmark's setting)."""

IN_LOOP_COMPUTE_TYPE = "int8"
"""The model in the loop runs on CTranslate2 at this compute type (:mod:`.ct2_engine`) unless
:data:`ENGINE_ENV` names llama.cpp: ``gocfdr bench --only slm`` measures both against the
transformers path, speed and answers."""
ENGINE_ENV = "GOCFDR_SLM_ENGINE"
"""The engine of the model in the loop: ``ct2-int8`` (unset: the default, a wheel of the
lock) or ``llama-cpp`` (the faster decoder, built by ``make setup-llama``)."""
IN_LOOP_ENGINES = ("ct2-int8", "llama-cpp")


def in_loop_engine() -> str:
    """The engine :data:`ENGINE_ENV` names (a :class:`ScenarioError` naming the variable for
    any other value, so the command exits 2 with one line)."""
    from gocfdr_des.errors import ScenarioError

    name = os.environ.get(ENGINE_ENV) or IN_LOOP_ENGINES[0]
    if name not in IN_LOOP_ENGINES:
        raise ScenarioError(
            f"{ENGINE_ENV}={name[:40]!r} names no in-loop engine; use one of "
            + ", ".join(IN_LOOP_ENGINES),
            path=ENGINE_ENV,
        )
    return name


@cache
def _loaded(adapter: str, constrained: bool, engine_name: str):
    from gocfdr_des.slm.decoding import SchemaConstraint

    threads = int(os.environ.get(THREADS_ENV) or 1)
    if engine_name == "llama-cpp":
        from gocfdr_des.slm.llama_engine import load_llama_student

        engine: Any = load_llama_student(Path(adapter), threads)
    else:
        from gocfdr_des.slm.ct2_engine import load_ct2_student

        engine = load_ct2_student(Path(adapter), IN_LOOP_COMPUTE_TYPE, threads)
    constraint = (
        SchemaConstraint(engine.tokenizer, vocab_size=engine.vocab_size) if constrained else None
    )
    return engine, constraint


def slm_commander(adapter: Path, *, constrained: bool = True, max_new_tokens: int = 96):
    """``(prompt, schema) -> text`` from the adapter's model (greedy, on :func:`in_loop_engine`)."""
    engine, constraint = _loaded(str(adapter), constrained, in_loop_engine())

    def commander(prompt: str, schema: dict) -> str:
        grammar = constraint.compiled(schema) if constraint is not None else None
        return engine.generate(prompt, max_new_tokens=max_new_tokens, grammar=grammar).text

    return commander


def model_strategy(spec: ScenarioSpec, fault: str):
    """The episode strategy factory of a point whose GoC task model is a fine-tuned SLM
    (None otherwise)."""
    fdr = spec.fdr
    if fdr is None or "task_model" not in framework_named(fdr.framework).tunable_roles:
        return None
    adapter = adapter_dir(getattr(fdr, fdr.framework).task_model)
    if adapter is None:
        return None
    from gocfdr_des.slm.recovery import ModelRecovery

    commander = slm_commander(adapter)

    def make(episode):
        streams = episode.streams
        # greedy decoding repeats its answer to the same prompt, so a rejected answer goes
        # to the teacher at once (a retry would only count the same answer twice)
        return ModelRecovery(
            episode, streams.planner, streams.attempt, fdr, fault, commander, retries=0
        )

    return make
