"""The ``gocfdr slm`` subcommands' arguments: dataset, train, distill, eval, representations
and card, each bound to its command function in :mod:`gocfdr_des.slm.cli`."""

from __future__ import annotations

from typing import Any

from gocfdr_des.results.command_folder import add_force_argument
from gocfdr_des.results.scratch import with_private_torch_caches
from gocfdr_des.slm.cli import (
    card_command,
    dataset_command,
    distill_command,
    eval_command,
    representations_command,
    train_command,
)
from gocfdr_des.slm.ct2_engine import ENGINES
from gocfdr_des.slm.representations import DEFAULT_REPRESENTATION, REPRESENTATIONS

__all__ = ["add_slm_parser"]


def _add_distill_parser(slm: Any) -> None:
    """``gocfdr slm distill``."""
    r = slm.add_parser(
        "distill", help="online distillation: the student acts, the teacher corrects its failures"
    )
    r.add_argument("--data", required=True, help="the `gocfdr slm dataset` folder (its split)")
    r.add_argument("--adapter", required=True, help="the fine-tuned adapter (slm train's)")
    r.add_argument("--out", required=True, help="run folder (rounds; a rerun resumes)")
    r.add_argument("--rounds", type=int, default=2, help="distillation rounds")
    r.add_argument("--scenes-per-round", type=int, default=120, help="fresh train scenes per round")
    r.add_argument("--epochs", type=int, default=2, help="passes over the corrections per round")
    r.add_argument("--lr", type=float, default=1e-3, help="AdamW learning rate (Table I)")
    r.add_argument("--seed", type=int, default=0, help="seed of the order and the dropout")
    r.add_argument(
        "--free", action="store_true", help="unconstrained decoding (default: as in the loop)"
    )
    r.add_argument("--workers", type=int, default=1, help="processes for the episodes")
    r.add_argument("--threads", type=int, default=None, help="torch CPU threads")
    add_force_argument(r)
    r.set_defaults(func=with_private_torch_caches(distill_command))


def _add_dataset_parser(slm: Any) -> None:
    """``gocfdr slm dataset``."""
    d = slm.add_parser("dataset", help="co-simulated faults -> prompts + teacher answers")
    d.add_argument("--out", required=True, help="dataset folder (a rerun resumes it)")
    d.add_argument(
        "--episodes-task-level",
        type=int,
        default=450,
        help="task-level episodes per task; each is one scene, and scenes are split into "
        "train / val / test by a seeded draw, so a few scenes can leave a split empty",
    )
    d.add_argument(
        "--episodes-motion-level",
        type=int,
        default=12,
        help="motion-level episodes per task (the first scenes of the task-level ones)",
    )
    d.add_argument(
        "--workers",
        type=int,
        default=1,
        help="episodes run in this many processes (the files do not depend on it)",
    )
    d.add_argument("--seed", type=int, default=12, help="the split's seed")
    add_force_argument(d)
    d.set_defaults(func=with_private_torch_caches(dataset_command))


def _add_train_parser(slm: Any) -> None:
    """``gocfdr slm train``."""
    t = slm.add_parser("train", help="LoRA fine-tune SmolLM2-135M-Instruct on the dataset")
    t.add_argument("--data", required=True, help="a `gocfdr slm dataset` folder")
    t.add_argument("--out", required=True, help="run folder (checkpoints; resumes from them)")
    t.add_argument("--steps", type=int, default=300, help="optimiser steps")
    t.add_argument("--batch-size", type=int, default=1, help="examples per step")
    t.add_argument("--lr", type=float, default=1e-3, help="AdamW learning rate (Table I)")
    t.add_argument("--rank", type=int, default=8, help="LoRA rank")
    t.add_argument("--seed", type=int, default=0, help="seed of the adapter and the example order")
    t.add_argument("--max-minutes", type=float, default=None, help="stop early, checkpointed")
    t.add_argument("--checkpoint-every", type=int, default=10, help="steps between checkpoints")
    t.add_argument(
        "--top-layers", type=int, default=0, help="LoRA on the top N layers (0: all, the paper's)"
    )
    t.add_argument("--weight-decay", type=float, default=0.01, help="AdamW weight decay (Table I)")
    t.add_argument("--lora-dropout", type=float, default=0.1, help="LoRA dropout (Table I)")
    t.add_argument(
        "--device", choices=["cpu", "cuda"], default=None, help="default: cuda when present"
    )
    t.add_argument("--threads", type=int, default=None, help="torch CPU threads")
    _add_representation_argument(t)
    add_force_argument(t)
    t.set_defaults(func=with_private_torch_caches(train_command))


def _add_representation_argument(parser: Any) -> None:
    parser.add_argument(
        "--representation",
        choices=list(REPRESENTATIONS),
        default=DEFAULT_REPRESENTATION,
        help="the observation in the prompts: "
        + "; ".join(f"{name}: {r.carries}" for name, r in REPRESENTATIONS.items()),
    )


def _add_eval_parser(slm: Any) -> None:
    """``gocfdr slm eval``."""
    e = slm.add_parser("eval", help="validity, agreement and co-simulated success on test")
    e.add_argument("--data", required=True, help="a `gocfdr slm dataset` folder (its test split)")
    e.add_argument(
        "--adapter",
        action="append",
        default=None,
        help="a LoRA adapter folder, as PATH or LABEL=PATH (repeatable; default models/slm, "
        "labelled 'lora'), or 'none'",
    )
    e.add_argument(
        "--split",
        choices=["test", "test_unseen", "val"],
        default="test",
        help="held-out split: test scenes in seen wordings, or in held-out wordings",
    )
    e.add_argument("--out", required=True, help="folder of results.json, answers.jsonl, report.md")
    e.add_argument("--prompts", type=int, default=16, help="held-out prompts evaluated")
    e.add_argument("--max-new-tokens", type=int, default=120, help="longest answer generated")
    e.add_argument(
        "--seed", type=int, default=0, help="recorded in results.json (decoding is greedy)"
    )
    e.add_argument(
        "--variants",
        default=None,
        help="the generated variants, comma-separated: base, base+constrained, LABEL and "
        "LABEL+constrained for each adapter (default: all; the teacher is always scored)",
    )
    e.add_argument("--threads", type=int, default=None, help="torch CPU threads")
    e.add_argument(
        "--engine",
        choices=ENGINES,
        default="transformers",
        help="where the answers are generated: transformers, or CTranslate2 at float32 or int8 "
        "(compared prompt by prompt with the adapter folder's eval_answers.jsonl)",
    )
    _add_representation_argument(e)
    add_force_argument(e)
    e.set_defaults(func=with_private_torch_caches(eval_command))


def _add_representations_parser(slm: Any) -> None:
    """``gocfdr slm representations``."""
    r = slm.add_parser(
        "representations",
        help="the same student trained and evaluated on each framework's representation",
    )
    r.add_argument("--data", required=True, help="a `gocfdr slm dataset` folder (all row kinds)")
    r.add_argument("--out", required=True, help="study folder (one run per representation)")
    r.add_argument("--steps", type=int, default=300, help="fine-tuning steps of each student")
    r.add_argument("--prompts", type=int, default=100, help="held-out prompts evaluated")
    r.add_argument(
        "--split", choices=["test", "test_unseen", "val"], default="test_unseen",
        help="held-out split the students are evaluated on",
    )  # fmt: skip
    r.add_argument(
        "--only", default=None, help="comma-separated representations (default: all four)"
    )
    r.add_argument("--threads", type=int, default=None, help="torch CPU threads")
    add_force_argument(r)
    r.set_defaults(func=with_private_torch_caches(representations_command))


def add_slm_parser(sub: Any) -> None:
    """Register ``gocfdr slm ...`` on the top-level subparsers."""
    p = sub.add_parser(
        "slm", help="recovery SLM: dataset, LoRA fine-tune, distillation, evaluation, card"
    )
    slm = p.add_subparsers(dest="slm_command", required=True)

    _add_dataset_parser(slm)
    _add_train_parser(slm)
    _add_distill_parser(slm)
    _add_eval_parser(slm)
    _add_representations_parser(slm)
    c = slm.add_parser("card", help="write the adapter folder's MODEL_CARD.md from its files")
    c.add_argument("--adapter", default="models/slm", help="the adapter folder")
    c.add_argument("--check", action="store_true", help="only say whether the card is current")
    c.set_defaults(func=card_command)
