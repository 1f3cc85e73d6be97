"""``gocfdr slm dataset | train | distill | eval | card``: the recovery SLM.

Each ``--out`` follows ``gocfdr run``'s rules (:mod:`gocfdr_des.results.command_folder`),
checked before any episode runs or any model loads; torch's compile caches go to a
temporary folder removed when the command ends.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gocfdr_des.errors import ScenarioError
from gocfdr_des.results.command_folder import CommandFolder, add_force_argument
from gocfdr_des.results.scratch import with_private_torch_caches
from gocfdr_des.slm.ct2_engine import ENGINES
from gocfdr_des.slm.representations import DEFAULT_REPRESENTATION, REPRESENTATIONS

if TYPE_CHECKING:
    from gocfdr_des.slm.dataset import DatasetConfig

__all__ = ["add_slm_parser"]


def _threads(args: argparse.Namespace) -> None:
    """Torch's intra-op threads from ``--threads`` (see :func:`set_torch_threads`)."""
    from gocfdr_des.slm.student import set_torch_threads

    set_torch_threads(getattr(args, "threads", None))


MAX_EPISODES = 2000
"""Co-simulated episodes per task and level a dataset may ask for (each is seconds of
physics: 2000 per task is hours; the paper-scale set is about 1000 rows)."""


MAX_STEPS = 100_000
"""Optimiser steps of one training run (the shipped adapter took 300)."""
MAX_BATCH = 64
"""Examples per step (a 135M model at 1-2k tokens an example)."""
MAX_RANK = 256
"""LoRA rank (the paper's Table I: 8; 256 is already a third of the 576-wide model)."""
MAX_THREADS = 256
"""Torch CPU threads."""
MAX_NEW_TOKENS = 4096
"""Longest answer generated (a recovery command is about 100 tokens)."""
MAX_SEED = 2**64 - 1
"""Largest seed ``torch.manual_seed`` takes."""
STUDENT_CARD = "smollm2-135m-recovery"
"""The model card of the student (SmolLM2-135M-Instruct): its layers bound --top-layers."""


def _at_most(args: argparse.Namespace, **limits: int) -> None:
    """Refuse any of the options (attribute names of ``args``) above its limit."""
    for name, most in limits.items():
        value = getattr(args, name)
        if value is not None and value > most:
            flag = "--" + name.replace("_", "-")
            raise ScenarioError(f"{value:g} must be at most {most:g}", path=flag)


def _at_least(args: argparse.Namespace, low: float, *names: str) -> None:
    """Refuse any of the options ``names`` (attribute names of ``args``) below ``low``."""
    for name in names:
        value = getattr(args, name)
        if value is not None and not value >= low:
            flag = "--" + name.replace("_", "-")
            raise ScenarioError(f"{value:g} must be at least {low:g}", path=flag)


def _finite_positive(args: argparse.Namespace, *names: str) -> None:
    """Refuse any of the options ``names`` (attribute names of ``args``) that is given and
    not a finite number above zero."""
    for name in names:
        value = getattr(args, name)
        if value is not None and not 0 < value < float("inf"):
            raise ScenarioError(
                f"{value:g} must be finite and > 0", path=f"--{name.replace('_', '-')}"
            )


def _dataset(args: argparse.Namespace) -> int:
    from gocfdr_des.slm.dataset import DatasetConfig, build_dataset, planned_scene_seeds

    _at_least(args, 1, "episodes_task_level", "episodes_motion_level", "workers")
    _at_most(args, workers=MAX_THREADS)
    _at_least(args, 0, "seed")  # a seed sequence's entropy is a non-negative integer
    for flag, value in (
        ("--episodes-task-level", args.episodes_task_level),
        ("--episodes-motion-level", args.episodes_motion_level),
    ):
        if value > MAX_EPISODES:
            raise ScenarioError(f"{value} must be at most {MAX_EPISODES}", path=flag)
    config = DatasetConfig(
        episodes_task_level=args.episodes_task_level,
        episodes_motion_level=args.episodes_motion_level,
        seed=args.seed,
    )
    folder = CommandFolder(args.out, "slm dataset", force=args.force)
    seeds = planned_scene_seeds(config)  # the episodes' draws, before any of them runs
    _refuse_empty_splits(
        [s for s, n in _scenes_per_split(seeds, config).items() if not n], seeds, config
    )
    with folder as out:
        manifest = build_dataset(out, config, workers=args.workers)
    _check_splits(manifest, config)
    from gocfdr_des.slm.overlap import overlap_lines

    print(json.dumps(manifest["rows"]))
    print("\n".join(overlap_lines(manifest["overlap"])))
    return 0


def _check_splits(manifest: dict[str, Any], config: DatasetConfig) -> None:
    """Refuse a dataset with an empty split: each scene falls in train, val or test by a
    seeded draw, so a few scenes can leave a split empty (the default 40 fill all three)."""
    from gocfdr_des.slm.dataset import SCENE_SPLITS

    empty = [split for split in SCENE_SPLITS if not manifest["rows"].get(split)]
    _refuse_empty_splits(empty, {e["scene_seed"] for e in manifest["episodes"]}, config)


def _scenes_per_split(seeds: set[int], config: DatasetConfig) -> dict[str, int]:
    from gocfdr_des.slm.dataset import SCENE_SPLITS, split_of

    return {split: sum(split_of(seed, config) == split for seed in seeds) for split in SCENE_SPLITS}


def _refuse_empty_splits(empty: list[str], seeds: set[int], config: DatasetConfig) -> None:
    """The refusal of a dataset whose splits ``empty`` hold nothing (none: no refusal)."""
    from gocfdr_des.slm.dataset import SCENE_SPLITS as SPLITS
    from gocfdr_des.slm.dataset import DatasetConfig

    if not empty:
        return
    scenes = _scenes_per_split(seeds, config)
    shares = {
        "train": 1.0 - config.val_fraction - config.test_fraction,
        "val": config.val_fraction,
        "test": config.test_fraction,
    }
    raise ScenarioError(
        f"the {' and '.join(empty)} split{'s are' if len(empty) > 1 else ' is'} empty: "
        f"{len(seeds)} scene(s) fell {' / '.join(f'{scenes[s]} {s}' for s in SPLITS)} (each "
        f"scene's split is a seeded draw: {', '.join(f'{shares[s]:.0%} {s}' for s in SPLITS)}); "
        f"raise --episodes-task-level (the default {DatasetConfig().episodes_task_level} fills "
        "every split; the episodes already run are kept)",
        path="--episodes-task-level",
    )


def _train(args: argparse.Namespace) -> int:
    from gocfdr_des.slm.train import TrainConfig, train

    _at_least(args, 1, "steps", "batch_size", "rank", "checkpoint_every", "threads")
    _at_least(args, 0, "top_layers", "seed")
    _at_most(args, steps=MAX_STEPS, batch_size=MAX_BATCH, rank=MAX_RANK, threads=MAX_THREADS)
    _at_most(args, seed=MAX_SEED, top_layers=_student_layers())
    for name, low, high in (("weight_decay", 0.0, 1.0), ("lora_dropout", 0.0, 0.9)):
        value = getattr(args, name)
        if not low <= value <= high:
            flag = "--" + name.replace("_", "-")
            raise ScenarioError(f"{value:g} must be between {low:g} and {high:g}", path=flag)
    _finite_positive(args, "lr", "max_minutes")
    folder = CommandFolder(args.out, "slm train", force=args.force)
    _threads(args)
    config = TrainConfig(
        steps=args.steps,
        batch_size=args.batch_size,
        learning_rate=args.lr,
        lora_rank=args.rank,
        seed=args.seed,
        max_minutes=args.max_minutes,
        checkpoint_every=args.checkpoint_every,
        top_layers=args.top_layers or None,
        weight_decay=args.weight_decay,
        lora_dropout=args.lora_dropout,
        framework=REPRESENTATIONS[args.representation].rows,
    )
    with folder as out:
        summary = train(Path(args.data), out, config, device=args.device)
    print(json.dumps(summary, indent=1))
    return 0


def _student_layers() -> int:
    """The student's transformer layers (its model card): the most --top-layers adapts."""
    from gocfdr_des.compute.cards import ModelCard, model_card

    card = model_card(STUDENT_CARD)
    assert isinstance(card, ModelCard)  # a local model, not an API
    return card.layers


def _check_adapter_folder(value: str, flag: str = "--adapter") -> Path:
    """``value`` as a LoRA adapter folder, checked before any model loads."""
    from gocfdr_des.slm.student import check_adapter, check_adapter_weights

    if not Path(value).is_dir():
        raise ScenarioError(
            f"{value!r} is not a folder (a LoRA adapter, e.g. models/slm, or 'none')", path=flag
        )
    try:
        check_adapter(Path(value))
        check_adapter_weights(Path(value))
    except ScenarioError as exc:
        raise ScenarioError(exc.message, path=flag, source=exc.source) from None
    return Path(value)


MAX_ROUNDS = 50
"""Distillation rounds (each is minutes of generation and physics)."""


def _distill(args: argparse.Namespace) -> int:
    from gocfdr_des.slm.distill import DistillConfig, distill
    from gocfdr_des.slm.train import TrainConfig

    _at_least(args, 1, "rounds", "scenes_per_round", "epochs", "workers", "threads")
    _at_least(args, 0, "seed")
    _at_most(args, rounds=MAX_ROUNDS, scenes_per_round=3 * MAX_EPISODES, epochs=MAX_BATCH)
    _at_most(args, workers=MAX_THREADS, threads=MAX_THREADS, seed=MAX_SEED)
    _finite_positive(args, "lr")
    if not (Path(args.data) / "manifest.json").is_file():
        raise ScenarioError(
            f"{args.data} holds no manifest.json; make it with `gocfdr slm dataset --out "
            f"{args.data}`",
            path="--data",
        )
    adapter = _check_adapter_folder(args.adapter)
    folder = CommandFolder(args.out, "slm distill", force=args.force)
    _threads(args)
    config = DistillConfig(
        rounds=args.rounds,
        scenes_per_round=args.scenes_per_round,
        epochs=args.epochs,
        constrained=not args.free,
        workers=args.workers,
    )
    train_config = TrainConfig(learning_rate=args.lr, seed=args.seed)
    with folder as out:
        log = distill(Path(args.data), adapter, out, config, train_config)
    for entry in log["rounds"]:
        print(
            f"round {entry['round']}: student {entry['student_success']}/{entry['scenes']} "
            f"succeeded, failures {entry['failures']}, trained on {entry['trained_on']} "
            f"corrections ({entry['steps']} steps)"
        )
    return 0


def _representations(args: argparse.Namespace) -> int:
    from gocfdr_des.slm.representation_study import StudyConfig, representation_table, run_study
    from gocfdr_des.slm.train import read_split

    _at_least(args, 1, "steps", "prompts", "threads")
    _at_most(args, steps=MAX_STEPS, threads=MAX_THREADS)
    names = args.only.split(",") if args.only else list(REPRESENTATIONS)
    unknown = [n for n in names if n not in REPRESENTATIONS]
    if unknown:
        raise ScenarioError(
            f"unknown representation(s) {', '.join(repr(n[:40]) for n in unknown)}; expected "
            f"a comma-separated list of {', '.join(REPRESENTATIONS)}",
            path="--only",
        )
    for name in names:  # before any model loads: every representation's rows are there
        for split in ("train", args.split):
            read_split(Path(args.data), split, REPRESENTATIONS[name].rows)
    folder = CommandFolder(args.out, "slm representations", force=args.force)
    _threads(args)
    config = StudyConfig(
        steps=args.steps, prompts=args.prompts, split=args.split, representations=tuple(names)
    )
    with folder as out:
        summary = run_study(Path(args.data), out, config)
    print("\n".join(representation_table(summary)))
    return 0


def _card(args: argparse.Namespace) -> int:
    from gocfdr_des.slm.model_card import card_text, write_card

    folder = Path(args.adapter)
    needed = ("data/manifest.json", "finetuned/summary.json", "distill_log.json")
    missing = [name for name in needed if not (folder / name).is_file()]
    if missing:
        raise ScenarioError(
            f"{folder} lacks {', '.join(missing)} (the outputs of `gocfdr slm dataset`, "
            "`train` and `distill` copied into the adapter folder)",
            path="--adapter",
        )
    if args.check:
        same = (folder / "MODEL_CARD.md").is_file() and (
            (folder / "MODEL_CARD.md").read_text() == card_text(folder)
        )
        print("MODEL_CARD.md is " + ("what its files give" if same else "out of date"))
        return 0 if same else 1
    print(write_card(folder))
    return 0


def _add_distill_parser(slm: Any) -> None:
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
    r.set_defaults(func=with_private_torch_caches(_distill))


LABEL_CHARS = frozenset("abcdefghijklmnopqrstuvwxyz0123456789_-")
"""What an adapter's label (``--adapter LABEL=PATH``) may be made of."""


def _adapters(values: list[str] | None) -> dict[str, Path]:
    """``--adapter`` values (``PATH``, ``LABEL=PATH`` or ``none``) as label -> checked folder."""
    from gocfdr_des.slm.evaluate import DEFAULT_LABEL

    adapters: dict[str, Path] = {}
    for value in values or ["models/slm"]:
        if value == "none":
            continue
        label, _, path = value.rpartition("=") if "=" in value else (DEFAULT_LABEL, "", value)
        if not label or not set(label) <= LABEL_CHARS or label in ("base", "teacher"):
            raise ScenarioError(
                f"label {label[:40]!r} must be lower-case letters, digits, '_' or '-', and "
                "neither 'base' nor 'teacher'",
                path="--adapter",
            )
        if label in adapters:
            raise ScenarioError(f"label {label!r} is given twice", path="--adapter")
        adapters[label] = _check_adapter_folder(path)
    return adapters


def _eval(args: argparse.Namespace) -> int:
    from gocfdr_des.slm.evaluate import EvalConfig, evaluate, variant_names
    from gocfdr_des.slm.train import read_split

    _at_least(args, 1, "prompts", "max_new_tokens", "threads")
    _at_most(args, max_new_tokens=MAX_NEW_TOKENS, threads=MAX_THREADS)
    adapters = _adapters(args.adapter)  # before the model loads
    known = variant_names(tuple(adapters))
    variants = args.variants.split(",") if args.variants else list(known)
    unknown = [v for v in variants if v not in known]
    if unknown:
        raise ScenarioError(
            f"unknown variant(s) {', '.join(map(repr, unknown))}; expected a comma-separated "
            f"list of {', '.join(known)}",
            path="--variants",
        )
    rows = REPRESENTATIONS[args.representation].rows
    read_split(Path(args.data), args.split, rows)  # before the model loads: a missing split fails
    if args.engine == "llama-cpp":
        from gocfdr_des.slm.llama_engine import INSTALL_HINT, llama_available

        if not llama_available():
            raise ScenarioError(f"llama-cpp is not installed; {INSTALL_HINT}", path="--engine")
    folder = CommandFolder(args.out, "slm eval", force=args.force)
    _threads(args)
    config = EvalConfig(
        prompts=args.prompts,
        seed=args.seed,
        max_new_tokens=args.max_new_tokens,
        variants=tuple(variants),
        engine=args.engine,
        split=args.split,
        framework=rows,
    )
    with folder as out:
        report = evaluate(Path(args.data), adapters, out, config)
    print(report)
    return 0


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
    d.set_defaults(func=with_private_torch_caches(_dataset))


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
    t.set_defaults(func=with_private_torch_caches(_train))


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
    e.set_defaults(func=with_private_torch_caches(_eval))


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
    r.set_defaults(func=with_private_torch_caches(_representations))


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
    c.set_defaults(func=_card)
