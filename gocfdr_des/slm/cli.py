"""``gocfdr slm dataset | train | distill | eval | representations | card``: the command
functions of the recovery SLM (their arguments: :mod:`.cli_parsers`).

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
from gocfdr_des.results.command_folder import CommandFolder
from gocfdr_des.slm.representations import REPRESENTATIONS

if TYPE_CHECKING:
    from gocfdr_des.slm.dataset import DatasetConfig

__all__ = [
    "card_command",
    "dataset_command",
    "distill_command",
    "eval_command",
    "representations_command",
    "train_command",
]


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


def _listed(value: str | None, known: list[str], flag: str, what: str) -> list[str]:
    """The comma-separated ``value`` of ``flag`` (None: all of ``known``), each one known."""
    names = value.split(",") if value else list(known)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ScenarioError(
            f"unknown {what}(s) {', '.join(repr(n[:40]) for n in unknown)}; expected a "
            f"comma-separated list of {', '.join(known)}",
            path=flag,
        )
    return names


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


def dataset_command(args: argparse.Namespace) -> int:
    """``gocfdr slm dataset``: co-simulated faults into prompts and teacher answers."""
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


def train_command(args: argparse.Namespace) -> int:
    """``gocfdr slm train``: the LoRA fine-tune (stage 1)."""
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


def distill_command(args: argparse.Namespace) -> int:
    """``gocfdr slm distill``: online distillation (stage 2)."""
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


def representations_command(args: argparse.Namespace) -> int:
    """``gocfdr slm representations``: one student per representation."""
    from gocfdr_des.slm.representation_study import StudyConfig, representation_table, run_study
    from gocfdr_des.slm.train import read_split

    _at_least(args, 1, "steps", "prompts", "threads")
    _at_most(args, steps=MAX_STEPS, threads=MAX_THREADS)
    names = _listed(args.only, list(REPRESENTATIONS), "--only", "representation")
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


def card_command(args: argparse.Namespace) -> int:
    """``gocfdr slm card``: write or check the adapter folder's model card."""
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


def eval_command(args: argparse.Namespace) -> int:
    """``gocfdr slm eval``: the held-out evaluation."""
    from gocfdr_des.slm.evaluate import EvalConfig, evaluate, variant_names
    from gocfdr_des.slm.train import read_split

    _at_least(args, 1, "prompts", "max_new_tokens", "threads")
    _at_most(args, max_new_tokens=MAX_NEW_TOKENS, threads=MAX_THREADS)
    adapters = _adapters(args.adapter)  # before the model loads
    variants = _listed(args.variants, list(variant_names(tuple(adapters))), "--variants", "variant")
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
