"""Information content measured with one learner: the same student on each representation.

``gocfdr slm representations --data DIR --out OUT`` fine-tunes SmolLM2-135M with the same
LoRA settings, steps and example order on each representation's rows of the dataset
(:mod:`.representations`: GoC's 3D-SG, the keypoints, the textual constraints, the 2D-SG),
then evaluates each the same way: the first-round prompts of the held-out split, greedy and
constrained on the in-loop engine (CTranslate2 int8), success by executing the command in
the co-simulation. The rows of every representation carry the same teacher answer for the
same physics state, so only the observation differs; the teacher's success on those prompts
is the same for all and is reported once. Each representation is compared with the 3D-SG by
Fisher's exact test (two-sided) and Newcombe's interval of the difference.

Resumable: a representation whose training summary has the asked-for steps is not trained
again, and the evaluation reuses its cached answers. Writes ``representations.json`` (the
figures the model card's table is generated from) and ``REPRESENTATIONS.md``.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from gocfdr_des.slm.comparisons import compare
from gocfdr_des.slm.eval_report import count_cell
from gocfdr_des.slm.representations import DEFAULT_REPRESENTATION, REPRESENTATIONS

__all__ = ["StudyConfig", "representation_table", "run_study"]

SUMMARY_FILE = "representations.json"
TRAIN_FIELDS = ("train_rows", "steps", "train_s", "first_loss", "last_loss_mean10", "val_loss")
"""The training figures each representation's entry keeps."""
EVAL_FIELDS = ("schema_valid", "twin_ok", "agree", "success")
"""The evaluation counts each representation's entry keeps."""


@dataclass(frozen=True)
class StudyConfig:
    """The one training budget and evaluation every representation gets."""

    steps: int = 300
    prompts: int = 100
    split: str = "test_unseen"
    engine: str = "ct2-int8"
    representations: tuple[str, ...] = tuple(REPRESENTATIONS)
    seed: int = 0


def _trained(data: Path, folder: Path, name: str, config: StudyConfig) -> dict[str, Any]:
    """The training summary of ``name`` under ``folder`` (trained or resumed when it does
    not hold ``config.steps`` steps yet)."""
    from gocfdr_des.slm.train import TrainConfig, train

    path = folder / "summary.json"
    if path.is_file():
        summary = json.loads(path.read_text())
        if summary.get("steps") == config.steps:
            return summary
    rows = REPRESENTATIONS[name].rows
    train_config = TrainConfig(
        steps=config.steps, seed=config.seed, framework=rows, checkpoint_every=50
    )
    return train(data, folder, train_config)  # CUDA when present, as `gocfdr slm train`


def _evaluated(data: Path, folder: Path, name: str, config: StudyConfig) -> dict[str, Any]:
    """The held-out results of ``name``'s adapter (its constrained variant, as in the loop)."""
    from gocfdr_des.slm.evaluate import EvalConfig, evaluate

    eval_config = EvalConfig(
        prompts=config.prompts,
        variants=(f"{name}+constrained",),
        engine=config.engine,
        split=config.split,
        framework=REPRESENTATIONS[name].rows,
    )
    out = folder / f"eval_{config.split}"
    done = out / "results.json"
    asked = json.loads(json.dumps(asdict(eval_config)))
    if not (done.is_file() and json.loads(done.read_text()).get("config") == asked):
        evaluate(data, {name: folder / "adapter"}, out, eval_config)
    evaluated = json.loads(done.read_text())
    evaluated["empty_plans"] = _empty_plans(out / "answers.jsonl", f"{name}+constrained")
    return evaluated


def _empty_plans(answers: Path, variant: str) -> int:
    """How many of ``variant``'s answers are the empty plan (nothing moved)."""
    from gocfdr_des.results.store import read_jsonl

    count = 0
    for item in read_jsonl(answers, what="answers"):
        if item.get("variant") == variant:
            with contextlib.suppress(ValueError, AttributeError):
                count += json.loads(item["text"]).get("plan") == []
    return count


def run_study(data: Path, out: Path, config: StudyConfig = StudyConfig()) -> dict[str, Any]:
    """Train and evaluate every representation of ``config``; returns the study summary."""
    entries: dict[str, Any] = {}
    teacher: dict[str, Any] | None = None
    for name in config.representations:
        folder = out / name
        trained = _trained(data, folder, name, config)
        evaluated = _evaluated(data, folder, name, config)
        result = evaluated["results"][f"{name}+constrained"]
        teacher = teacher or evaluated["results"]["teacher"]
        entries[name] = {
            "rows": REPRESENTATIONS[name].rows,
            "carries": REPRESENTATIONS[name].carries,
            "train": {key: trained.get(key) for key in TRAIN_FIELDS},
            "n": result["n"],
            **{key: result[key] for key in EVAL_FIELDS},
            "teacher_success": evaluated["results"]["teacher"]["success"],
            "empty_plans": evaluated["empty_plans"],
        }
    summary = {
        "config": config.__dict__ | {"representations": list(config.representations)},
        "machine": _machine(),
        "teacher": teacher,
        "representations": entries,
        "against_3d_sg": _comparisons(entries),
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / SUMMARY_FILE).write_text(json.dumps(summary, indent=1))
    (out / "REPRESENTATIONS.md").write_text("\n".join(representation_table(summary)) + "\n")
    return summary


def _machine() -> dict[str, Any]:
    from gocfdr_des.slm.train import machine

    return machine()


def _comparisons(entries: dict[str, Any]) -> list[dict[str, Any]]:
    """Each representation against the 3D-SG: Fisher two-sided and Newcombe's interval."""
    if DEFAULT_REPRESENTATION not in entries:
        return []
    results = {name: {"n": e["n"], "success": e["success"]} for name, e in entries.items()}
    return [
        compare(name, DEFAULT_REPRESENTATION, results, "less")
        for name in entries
        if name != DEFAULT_REPRESENTATION
    ]


def representation_table(summary: dict[str, Any]) -> list[str]:
    """The study as a Markdown table (rates with 95 % Wilson intervals) and its tests."""
    cfg, entries = summary["config"], summary["representations"]
    lines = [
        f"Each representation: the same LoRA fine-tune ({cfg['steps']} steps, batch 1, Table "
        f"I's settings, seed {cfg['seed']}), {cfg['prompts']} first-round prompts of "
        f"`{cfg['split']}`, constrained greedy on {cfg['engine']}, success executed in the "
        "co-simulation.",
        "",
        "| representation | what the prompt carries | final train loss | schema-valid | "
        "twin-valid | agrees with teacher | empty plans | success |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, e in entries.items():
        loss = e["train"].get("last_loss_mean10")
        cells = [count_cell(e[key], e["n"]) for key in EVAL_FIELDS]
        cells.insert(len(cells) - 1, f"{e.get('empty_plans', '-')}/{e['n']}")
        loss_cell = f"{loss:.3f}" if isinstance(loss, float) else "-"
        lines.append(f"| {name} | {e['carries']} | {loss_cell} | {' | '.join(cells)} |")
    teacher = summary.get("teacher")
    if teacher is not None:
        n = next(iter(entries.values()))["n"]
        lines += ["", f"The teacher on the same prompts: {count_cell(teacher['success'], n)}."]
    lines.append("")
    for c in summary.get("against_3d_sg", []):
        lo, hi = c["newcombe95"]
        lines.append(
            f"- {c['challenger']} against 3d_sg: {100 * c['difference']:+.0f} points "
            f"[{100 * lo:+.0f}, {100 * hi:+.0f}], Fisher two-sided p = "
            f"{c['fisher_p_two_sided']:.3g}"
        )
    return lines
