"""Held-out evaluation of the recovery SLM (paper Sec. V-D: 92 % / 72 % / about 92 %).

``gocfdr slm eval --data DIR --out OUT`` takes the first-round GoC task-level prompts of the
test split (one per test episode; scenes never seen in training), answers each with the
base SmolLM2 (no fine-tune), the LoRA SmolLM2 and the teacher, each with and without
decoding constrained to the command's JSON Schema (:mod:`.decoding`), and reports per
variant: output validity (parses, schema-valid, passes the digital twin's check), exact
agreement with the teacher's command (the same action list), and success when the command
is executed in the co-simulation: the episode of that scene is re-run to its stop with the
answer as the recovery command of its one attempt (``fdr.max_attempts = 1``, so nothing
else can rescue it) and the task's success check decides. Intervals are 95 % Wilson score
intervals; the report's verdict on the paper's ordering rests on them
(:func:`ordering_verdict`: a sample too small to separate them says so). Answers that are
identical share one co-simulated episode.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from gocfdr_des.errors import ScenarioError
from gocfdr_des.results.store import read_jsonl
from gocfdr_des.slm.answers import Answerer, all_cached, generate_all
from gocfdr_des.slm.command import check_command
from gocfdr_des.slm.comparisons import paper_comparisons
from gocfdr_des.slm.ct2_engine import ENGINES
from gocfdr_des.slm.eval_report import report_text, wilson_interval
from gocfdr_des.slm.execution import context_at_stop, run_with_command, task_schema
from gocfdr_des.slm.train import read_split
from gocfdr_des.vocabulary import PROPOSED_FRAMEWORK
from gocfdr_des.world.task.specs import TASK_NAMES

__all__ = ["ENGINES", "EvalConfig", "answerers", "evaluate", "test_prompts", "variant_names"]

DEFAULT_LABEL = "lora"
"""The label of an adapter given without one (``--adapter PATH``)."""
SUFFIXES = ("", "+constrained")
"""Each model's two variants: free and schema-constrained decoding."""
VARIANTS = tuple(f"{name}{suffix}" for name in ("base", DEFAULT_LABEL) for suffix in SUFFIXES)
"""The generated variants with one unlabelled adapter (the teacher is always scored)."""


def variant_names(labels: tuple[str, ...]) -> tuple[str, ...]:
    """The variants `gocfdr slm eval --variants` accepts with adapters ``labels``."""
    return tuple(f"{name}{suffix}" for name in ("base", *labels) for suffix in SUFFIXES)


@dataclass(frozen=True)
class EvalConfig:
    prompts: int = 16
    max_new_tokens: int = 120
    seed: int = 0
    variants: tuple[str, ...] = VARIANTS
    engine: str = "transformers"
    split: str = "test"
    framework: str = PROPOSED_FRAMEWORK  # the rows' kind: a representation's (.representations)


def test_prompts(
    data: Path, count: int, split: str = "test", framework: str = PROPOSED_FRAMEWORK
) -> list[dict[str, Any]]:
    """The first-round task-level rows of ``framework`` (GoC's by default) in the split, one
    per episode, taken from the tasks in turn (so a small ``count`` still covers every
    task)."""
    rows = read_split(data, split, framework, "task")  # every row checked
    seen: set[tuple[str, int]] = set()
    per_task: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        replication = r.get("replication")
        key = (str(r.get("task")), replication if isinstance(replication, int) else -1)
        first = r.get("attempt") == 1 and isinstance(r.get("task"), str)
        if first and key not in seen:
            seen.add(key)
            per_task.setdefault(r["task"], []).append(r)
    out: list[dict[str, Any]] = []
    queues = [list(q) for q in per_task.values()]
    while len(out) < count and any(queues):
        for q in queues:
            if q and len(out) < count:
                out.append(q.pop(0))
    return out


def checked_test_prompts(
    data: Path, count: int, split: str = "test", framework: str = PROPOSED_FRAMEWORK
) -> list[dict[str, Any]]:
    """:func:`test_prompts`, refusing (a :class:`ScenarioError` naming ``--data``) a test
    split that holds none, or one of a task no scene is built for."""
    rows = test_prompts(data, count, split, framework)
    test = data / f"{split}.jsonl"
    remedy = f"make the folder with `gocfdr slm dataset --out {data}`"
    if not rows:
        raise ScenarioError(
            f"{test} holds no first-round (attempt 1) {framework} task-level prompt with a task to "
            f"evaluate; {remedy}",
            path="--data",
        )
    unknown = sorted({str(r["task"]) for r in rows} - set(TASK_NAMES))
    if unknown:
        shown = ", ".join(repr(t[:40]) for t in unknown[:3])
        raise ScenarioError(
            f"{test} names unknown task(s) {shown} (known: {', '.join(TASK_NAMES)}); {remedy}",
            path="--data",
        )
    return rows


def evaluate(
    data: Path, adapters: dict[str, Path], out: Path, config: EvalConfig = EvalConfig()
) -> str:
    """Run the evaluation of the base model and each labelled adapter; writes
    ``results.json``, ``answers.jsonl`` and ``report.md``."""
    known = variant_names(tuple(adapters))
    unknown = sorted(set(config.variants) - set(known))
    if unknown:
        raise ValueError(
            f"unknown --variants {', '.join(unknown)}; expected some of {', '.join(known)}"
        )
    rows = checked_test_prompts(data, config.prompts, config.split, config.framework)
    out.mkdir(parents=True, exist_ok=True)
    answers, generation_s = _generate_variants(rows, adapters, out, config)
    answers["teacher"] = [{"text": r["output"], "tokens": 0, "wall_s": 0.0} for r in rows]
    contexts = [context_at_stop(r) for r in tqdm(rows, desc="contexts at stop", unit="ep")]
    cache: dict[tuple[int, str], dict[str, Any]] = {}
    with (out / "answers.jsonl").open("w") as fh:
        results = {
            variant: _score_variant(variant, gens, rows, contexts, cache, fh)
            for variant, gens in answers.items()
        }
    summary = {
        "config": asdict(config),
        "adapters": {label: str(path) for label, path in adapters.items()},
        "split": config.split,
        "prompts": len(rows),
        "generation_s": round(generation_s, 1),
        "results": results,
        "comparisons": paper_comparisons(results, tuple(adapters)),
        "equal_to_reference": _equal_to_reference(answers, rows, adapters),
    }
    (out / "results.json").write_text(json.dumps(summary, indent=1))
    _write_references(out, tuple(adapters))
    report = report_text(summary)
    (out / "report.md").write_text(report)
    return report


def answerers(
    model, tokenizer, constraint, config: EvalConfig, adapter: Path | None = None
) -> tuple[Answerer, Answerer]:
    """(free, constrained) greedy answers of ``model`` (the base with ``adapter``) on the
    configured engine."""
    if config.engine == "transformers":
        from gocfdr_des.slm.student import generate

        def free(row):
            return generate(
                model, tokenizer, row["instruction"], max_new_tokens=config.max_new_tokens
            )

        def constrained(row):
            proc = constraint.processor(task_schema(row["task"]))
            return generate(
                model,
                tokenizer,
                row["instruction"],
                max_new_tokens=config.max_new_tokens,
                logits_processor=proc,
            )

        return free, constrained
    if config.engine == "llama-cpp":
        from gocfdr_des.slm.llama_engine import load_llama_student

        engine: Any = load_llama_student(adapter)
    else:
        from gocfdr_des.slm.ct2_engine import convert

        engine = convert(model, tokenizer, config.engine.removeprefix("ct2-"))

    def free_ct2(row):
        return engine.generate(row["instruction"], max_new_tokens=config.max_new_tokens)

    def constrained_ct2(row):
        grammar = constraint.compiled(task_schema(row["task"]))
        return engine.generate(
            row["instruction"], max_new_tokens=config.max_new_tokens, grammar=grammar
        )

    return free_ct2, constrained_ct2


REFERENCE_ANSWERS = "eval_answers.jsonl"
"""The adapter folder's committed answers that another engine's answers are compared with,
prompt by prompt: the variants ``base[+constrained]`` and ``adapter[+constrained]`` (that
folder's own adapter)."""
REFERENCE_LABEL = "adapter"
"""The name of the folder's own adapter in its reference answers."""


def _write_references(out: Path, labels: tuple[str, ...]) -> None:
    """Per adapter, ``reference_<label>.jsonl``: the base's and that adapter's answers, the
    adapter named :data:`REFERENCE_LABEL` (what its folder's ``eval_answers.jsonl`` holds)."""
    answers = list(read_jsonl(out / "answers.jsonl", what="answers"))
    for label in labels:
        with (out / f"reference_{label}.jsonl").open("w") as fh:
            for item in answers:
                name, plus, suffix = item["variant"].partition("+")
                if name in ("base", label):
                    renamed = "base" if name == "base" else REFERENCE_LABEL
                    fh.write(json.dumps({**item, "variant": renamed + plus + suffix}) + "\n")


def _equal_to_reference(
    answers: dict[str, list[dict[str, Any]]], rows: list[dict[str, Any]], adapters: dict
) -> dict[str, list[int]]:
    """Per variant, [answers equal to the reference answer, prompts that have one]: each
    adapter's against its own folder's reference, the base's against the first folder's."""
    equal: dict[str, list[int]] = {}
    for label, folder in adapters.items():
        path = Path(folder) / REFERENCE_ANSWERS
        if not path.is_file():
            continue
        reference = {
            (a.get("variant"), a.get("task"), a.get("replication")): a.get("text")
            for a in read_jsonl(path, what="reference answers")
        }
        for suffix in SUFFIXES:
            for name, ref_name in ((label, REFERENCE_LABEL), ("base", "base")):
                variant = name + suffix
                if variant not in answers or variant in equal:
                    continue
                known = [
                    (reference[key], gen["text"])
                    for row, gen in zip(rows, answers[variant], strict=True)
                    if (key := (ref_name + suffix, row["task"], row["replication"])) in reference
                ]
                if known:
                    equal[variant] = [sum(a == b for a, b in known), len(known)]
    return equal


def _generate_variants(
    rows: list[dict[str, Any]], adapters: dict[str, Path], out: Path, config: EvalConfig
) -> tuple[dict[str, list[dict[str, Any]]], float]:
    """Every asked-for variant's answers (the base model and each adapter, each with and
    without schema-constrained decoding) and the seconds they took, loading aside."""
    from gocfdr_des.slm.decoding import SchemaConstraint
    from gocfdr_des.slm.student import load_base

    asked = list(config.variants)
    cached = all_cached(rows, asked, out)
    if cached is not None:  # a rerun that only rescores: no model loads
        return cached, sum(a["wall_s"] for answers in cached.values() for a in answers)
    answers: dict[str, list[dict[str, Any]]] = {}
    generation_s = 0.0
    for prefix, adapter in (("base", None), *adapters.items()):
        names = [f"{prefix}{suffix}" for suffix in SUFFIXES]
        wanted = [name for name in names if name in asked]
        done = all_cached(rows, wanted, out) if wanted else None
        if done is not None:  # this model's answers are all there: it need not load
            answers.update(done)
            generation_s += sum(a["wall_s"] for name in wanted for a in done[name])
        if done is not None or not wanted:
            continue
        model, tok = load_base()  # a fresh copy per adapter: peft wraps the model in place
        constraint = SchemaConstraint(tok, vocab_size=model.config.vocab_size)
        if adapter is not None:
            model = _with_lora(model, adapter)
        pair = answerers(model, tok, constraint, config, adapter)
        for name, answer in zip(names, pair, strict=True):
            if name in asked:
                t0 = time.perf_counter()
                answers[name] = generate_all(answer, rows, out / f"gen_{name}.jsonl")
                generation_s += time.perf_counter() - t0
    return answers, generation_s


def _with_lora(model, adapter: Path):
    from peft import PeftModel

    from gocfdr_des.slm.student import check_adapter

    check_adapter(adapter)
    lora = PeftModel.from_pretrained(model, str(adapter))
    lora.eval()
    return lora


def _score_variant(
    variant: str,
    gens: list[dict[str, Any]],
    rows: list[dict[str, Any]],
    contexts: list,
    cache: dict[tuple[int, str], dict[str, Any]],
    fh: Any,
) -> dict[str, Any]:
    """One variant's answers checked (parse, schema, twin), compared with the teacher's and
    executed in physics (each distinct command once, ``cache``); each answer to ``fh``."""
    counts = {"parses": 0, "schema_valid": 0, "twin_ok": 0, "agree": 0, "success": 0}
    for k, (row, gen) in enumerate(zip(rows, gens, strict=True)):
        world, context = contexts[k]
        check = check_command(world, context, gen["text"])
        agree = (
            check.parses
            and check.schema_valid
            and list(check.actions) == json.loads(row["output"])["plan"]
        )
        success = False
        if check.valid:
            key = (k, json.dumps(list(check.actions)))
            if key not in cache:
                cache[key] = run_with_command(row, gen["text"])
            success = cache[key]["success"]
        for name, ok in (
            ("parses", check.parses),
            ("schema_valid", check.schema_valid),
            ("twin_ok", check.valid),
            ("agree", agree),
            ("success", success),
        ):
            counts[name] += int(ok)
        answer = {
            "variant": variant,
            **gen,
            "task": row["task"],
            "replication": row["replication"],
            "check": check.reason,
            "agree": agree,
            "success": success,
        }
        fh.write(json.dumps(answer) + "\n")
    n = len(rows)
    return {
        "n": n,
        **{
            name: {"k": c, "rate": c / n, "wilson95": wilson_interval(c, n)}
            for name, c in counts.items()
        },
        "tokens_per_s": (sum(g["tokens"] for g in gens) / max(sum(g["wall_s"] for g in gens), 1e-9))
        if variant != "teacher"
        else None,
    }
