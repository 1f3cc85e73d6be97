"""What the dataset's held-out splits share with its train split, measured.

For the rows of one framework and level (the student's are GoC task level), each held-out
split is compared with train on four things: the scenes (task and initial-state seed; the
split is drawn per scene, so none should be shared), the instruction templates (the
``test_unseen`` split's wordings are never in train), whole prompts identical to a train
prompt, and answers (the teacher's command) that also appear in train. Answers repeat by
nature: a scene family has few correct plans, so a shared answer is not a leak; a shared
prompt would be.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from gocfdr_des.vocabulary import PROPOSED_FRAMEWORK

__all__ = ["overlap_lines", "split_overlap"]


def _of(rows: Iterable[dict[str, Any]], split: str, framework: str, level: str) -> list[dict]:
    wanted = (split, framework, level)
    return [r for r in rows if (r["split"], r["framework"], r["level"]) == wanted]


def _shared(held: list[dict], train_keys: set, key) -> int:
    return sum(key(r) in train_keys for r in held)


def split_overlap(
    rows: list[dict[str, Any]], framework: str = PROPOSED_FRAMEWORK, level: str = "task"
) -> dict[str, Any]:
    """Per held-out split: rows, distinct prompts and answers, and how many of its rows share
    a scene, a template, the whole prompt or the answer with the train split."""
    train = _of(rows, "train", framework, level)
    keys = {
        "scene": lambda r: (r["task"], r["scene_seed"]),
        "template": lambda r: (r["task"], r["template"]),
        "prompt": lambda r: r["instruction"],
        "answer": lambda r: r["output"],
    }
    train_keys = {name: {key(r) for r in train} for name, key in keys.items()}
    out: dict[str, Any] = {
        "framework": framework,
        "level": level,
        "train": {
            "rows": len(train),
            "distinct_prompts": len(train_keys["prompt"]),
            "distinct_answers": len(train_keys["answer"]),
        },
    }
    for split in sorted({r["split"] for r in rows} - {"train"}):
        held = _of(rows, split, framework, level)
        out[split] = {
            "rows": len(held),
            "distinct_prompts": len({r["instruction"] for r in held}),
            "distinct_answers": len({r["output"] for r in held}),
            **{
                f"shared_{name}": _shared(held, train_keys[name], key) for name, key in keys.items()
            },
        }
    return out


def overlap_lines(overlap: dict[str, Any]) -> list[str]:
    """The overlap as lines for a terminal or a model card."""
    train = overlap["train"]
    lines = [
        f"{overlap['framework']} {overlap['level']}-level rows: train {train['rows']} "
        f"({train['distinct_prompts']} distinct prompts, {train['distinct_answers']} answers)"
    ]
    for split, o in overlap.items():
        if split in ("framework", "level", "train"):
            continue
        n = o["rows"]
        lines.append(
            f"{split} {n} ({o['distinct_prompts']} distinct prompts, {o['distinct_answers']} "
            f"answers): shares with train {o['shared_scene']}/{n} scenes, "
            f"{o['shared_template']}/{n} wordings, {o['shared_prompt']}/{n} whole prompts, "
            f"{o['shared_answer']}/{n} answers"
        )
    return lines
