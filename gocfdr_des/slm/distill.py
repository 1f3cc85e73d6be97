"""Online knowledge distillation of the recovery SLM (paper Sec. IV-E, Eq. of L_KD).

``gocfdr slm distill --data DIR --adapter RUN/adapter --out DRUN`` continues a fine-tuned
adapter in rounds. In each round the student answers the first-round GoC task-level prompt
of fresh training scenes (new episodes of the cosim scenario whose scenes the dataset's
split draw puts in train, never a validation or test scene, never a scene the fine-tune saw)
as it does in the loop (CTranslate2 int8, constrained decoding unless ``--free``). Each
answer is judged as the paper does: the format and the digital twin's check at the stop,
then execution in physics and the task's success check. Each failure is restored (its
episode is re-run from the start: the same draws give the same state) and handed to the
teacher with the observation, the task and the failed answer (:mod:`.teacher`); the
teacher's corrected command becomes a training row (the prompt as input, the correction as
target, the reason kept beside it). The student is then trained on every correction so far
with the token-level cross-entropy on the teacher's answer under teacher forcing, hard
labels (the fine-tune's loss on the correction rows). Every round is logged and
checkpointed (``round_<k>/``: answers, outcomes, corrections, the adapter); a rerun resumes.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from tqdm import tqdm

from gocfdr_des.errors import ScenarioError
from gocfdr_des.rng import stream
from gocfdr_des.safe_read import MAX_LISTING_BYTES, read_json_limited
from gocfdr_des.slm.answers import generate_all
from gocfdr_des.slm.command import check_command
from gocfdr_des.slm.dataset import (
    DatasetConfig,
    assign_split,
    episode_name,
    run_episodes,
    split_of,
)
from gocfdr_des.slm.execution import context_at_stop, run_with_command
from gocfdr_des.slm.teacher import Correction, Failure, SymbolicTeacher, Teacher
from gocfdr_des.slm.train import TrainConfig, encode_example, fit_adapter, machine
from gocfdr_des.vocabulary import PROPOSED_FRAMEWORK

__all__ = ["DistillConfig", "distill", "distill_scenes", "judge"]

FIRST_REPLICATION = 10_000
"""The distillation episodes' replications start here: far above any dataset's (at most
``MAX_EPISODES`` per task), so their scenes are new to the fine-tune."""


SCENE_MARGIN = 1.15
"""Episodes run per scene wanted: an episode whose fault never stops the plan gives no
recovery prompt (about 5 % here), so a few more are run and the first ones kept."""


@dataclass(frozen=True)
class DistillConfig:
    """Rounds, scenes per round, passes over the corrections, decoding."""

    rounds: int = 2
    scenes_per_round: int = 120
    epochs: int = 2
    max_new_tokens: int = 96
    constrained: bool = True
    workers: int = 1


def distill_scenes(data_config: DatasetConfig, count: int, tasks: tuple[str, ...]):
    """``count`` (task, replication) pairs of train scenes from :data:`FIRST_REPLICATION`
    up, the tasks in turn (draws only, no physics)."""
    from gocfdr_des.cosim.episode_draws import episode_draws
    from gocfdr_des.slm.dataset import point_spec

    spec = point_spec("task", tasks[0])  # a replication's scene seed is the same for every task
    out: list[tuple[str, int]] = []
    rep = FIRST_REPLICATION
    while len(out) < count:
        seed = episode_draws(spec, rep).seed
        if split_of(seed, data_config) == "train":
            out.extend((t, rep) for t in tasks)
        rep += 1
    return out[:count]


def _scene_rows(out: Path, scenes, data_config: DatasetConfig, workers: int) -> list[dict]:
    """The first-round GoC task-level row (seen wording) of each scene, episodes run first."""
    episodes = out / "episodes"
    episodes.mkdir(parents=True, exist_ok=True)
    jobs = [("task", task, rep) for task, rep in scenes]
    run_episodes(episodes, jobs, data_config, workers)
    rows = []
    for job in jobs:
        data = read_json_limited(
            episodes / episode_name(job), MAX_LISTING_BYTES, "episode", expect=dict
        )
        first = [
            r
            for r in data["rows"]
            if r["framework"] == PROPOSED_FRAMEWORK and r["attempt"] == 1 and r["round"] == 1
            if assign_split(r, data_config) == "train"
        ]
        if first:
            rows.append(first[0])
    return rows


def judge(row: dict[str, Any], answer: str, context) -> tuple[bool, str, str]:
    """(success, failure kind, detail) of ``answer`` at the row's stop (``context`` is
    :func:`context_at_stop`'s): format and twin first, then physics."""
    world, ctx = context
    check = check_command(world, ctx, answer)
    if not (check.parses and check.schema_valid):
        return False, "format", check.reason
    if not check.valid:
        return False, "twin", check.reason
    result = run_with_command(row, answer)
    if result["success"]:
        return True, "", ""
    return False, "no_progress", "; ".join(result["reasons"])[:200] or "task check failed"


def _answerer(model, tokenizer, config: DistillConfig):
    """The student's answers as in the loop: the evaluation's CTranslate2 answerers at the
    in-loop compute type, constrained unless ``config.constrained`` is off."""
    from gocfdr_des.slm.decoding import SchemaConstraint
    from gocfdr_des.slm.evaluate import EvalConfig, answerers
    from gocfdr_des.slm.registry import IN_LOOP_COMPUTE_TYPE

    constraint = SchemaConstraint(tokenizer, vocab_size=model.config.vocab_size)
    engine = EvalConfig(max_new_tokens=config.max_new_tokens, engine=f"ct2-{IN_LOOP_COMPUTE_TYPE}")
    free, constrained = answerers(model, tokenizer, constraint, engine)
    return constrained if config.constrained else free


def _round(
    k: int, rows, model, tokenizer, teacher: Teacher, config: DistillConfig, folder: Path
) -> tuple[list[dict], dict[str, Any]]:
    """Round ``k``: the student's answers, their outcomes, the teacher's corrections."""
    folder.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    gens = generate_all(_answerer(model, tokenizer, config), rows, folder / "answers.jsonl")
    generation_s = time.perf_counter() - t0
    outcomes, corrections = [], []
    kinds = {"format": 0, "twin": 0, "no_progress": 0}
    for row, gen in tqdm(list(zip(rows, gens, strict=True)), desc=f"round {k} judge", unit="ep"):
        ok, kind, detail = judge(row, gen["text"], context_at_stop(row))
        outcomes.append(
            {
                "task": row["task"],
                "replication": row["replication"],
                "success": ok,
                "kind": kind,
                "detail": detail,
            }
        )
        if ok:
            continue
        kinds[kind] += 1
        fix: Correction = teacher.correct(Failure(row, gen["text"], kind, detail))
        corrections.append(
            {
                **row,
                "output": fix.command,
                "teacher_reason": fix.reason,
                "student_answer": gen["text"],
                "failure": kind,
                "distill_round": k,
            }
        )
    _write_jsonl(folder / "outcomes.jsonl", outcomes)
    _write_jsonl(folder / "corrections.jsonl", corrections)
    summary = {
        "round": k,
        "scenes": len(rows),
        "student_success": sum(o["success"] for o in outcomes),
        "failures": kinds,
        "corrections": len(corrections),
        "generation_s": round(generation_s, 1),
    }
    return corrections, summary


def _write_jsonl(path: Path, items: list[dict]) -> None:
    with path.open("w") as fh:
        for item in items:
            fh.write(json.dumps(item) + "\n")


def distill(
    data: Path,
    adapter: Path,
    out: Path,
    config: DistillConfig = DistillConfig(),
    train_config: TrainConfig | None = None,
    teacher: Teacher | None = None,
    student: tuple[Any, Any] | None = None,
) -> dict[str, Any]:
    """Distil the teacher into ``adapter`` (a fine-tuned one) under ``out``; returns the
    log. ``out/adapter`` is the last round's adapter. ``student`` (a trainable PEFT model and
    its tokenizer) replaces SmolLM2 with ``adapter`` (tests pass a tiny random Llama)."""
    from gocfdr_des.world.task.specs import TASK_NAMES

    teacher = teacher or SymbolicTeacher()
    train_config = train_config or TrainConfig()
    data_config = _dataset_config(data)
    wanted = config.rounds * config.scenes_per_round
    scenes = distill_scenes(data_config, math.ceil(SCENE_MARGIN * wanted), TASK_NAMES)
    rows = _scene_rows(out, scenes, data_config, config.workers)[:wanted]
    log_path = out / "distill_log.json"
    log = _read_log(log_path)
    finished = len(log["rounds"])
    start = out / f"round_{finished}" / "adapter" if finished else adapter
    model, tokenizer = student or _trainable_student(start)
    corrections: list[dict] = []
    for done in log["rounds"]:
        corrections += _read_corrections(out / f"round_{done['round']}")
    for k in range(len(log["rounds"]) + 1, config.rounds + 1):
        picked = rows[(k - 1) * config.scenes_per_round : k * config.scenes_per_round]
        _seed_torch(train_config.seed, k)
        new, summary = _round(k, picked, model, tokenizer, teacher, config, out / f"round_{k}")
        corrections += new
        summary.update(
            _train_round(model, tokenizer, corrections, config, train_config, out / f"round_{k}")
        )
        log["rounds"].append(summary)
        log_path.write_text(json.dumps(log, indent=1))
    log.update(
        **machine(),
        config=asdict(config),
        train_config=asdict(train_config),
        teacher=teacher.name,
        corrections=len(corrections),
        scenes=len(rows),
    )
    log_path.write_text(json.dumps(log, indent=1))
    _save(model, out / "adapter")
    return log


def _train_round(model, tokenizer, corrections, config, train_config, folder: Path) -> dict:
    """Train on every correction so far (``epochs`` passes); the round's adapter saved."""
    examples = [encode_example(tokenizer, r, train_config.max_tokens) for r in corrections]
    steps = config.epochs * len(examples)
    if steps:
        cfg = replace(train_config, steps=steps, batch_size=1)
        fit = fit_adapter(
            model, tokenizer, examples, folder / "checkpoint", cfg, "cpu", f"{folder.name} train"
        )
        figures = {
            "steps": fit.step,
            "train_s": round(fit.elapsed_s, 1),
            "first_loss": fit.log[0]["loss"],
            "last_loss": fit.log[-1]["loss"],
            "loss_log": [round(e["loss"], 5) for e in fit.log],
        }
    else:
        figures = {"steps": 0, "train_s": 0.0}
    _save(model, folder / "adapter")
    return {"trained_on": len(examples), **figures}


def _save(model, folder: Path) -> None:
    from gocfdr_des.slm.train import BASE_MODEL

    for cfg in model.peft_config.values():
        cfg.base_model_name_or_path = BASE_MODEL
    model.save_pretrained(str(folder), save_embedding_layers=False)


def _seed_torch(seed: int, k: int) -> None:
    """Torch's generator (LoRA dropout) from the ``slm / distill / round <k>`` stream."""
    import torch

    torch.manual_seed(int(stream(seed, "slm", "distill", "round", k).integers(2**62)))


def _trainable_student(start: Path):
    """The base model with the adapter ``start`` (the fine-tune's, or the last logged
    round's on a resumed run) loaded for training."""
    from peft import PeftModel

    from gocfdr_des.slm.student import check_adapter, load_base, offline

    offline()
    check_adapter(start)
    base, tokenizer = load_base()
    return PeftModel.from_pretrained(base, str(start), is_trainable=True), tokenizer


def _read_log(path: Path) -> dict[str, Any]:
    if not path.exists():
        return {"rounds": []}
    return read_json_limited(path, MAX_LISTING_BYTES, "distillation log", expect=dict)


def _read_corrections(folder: Path) -> list[dict]:
    from gocfdr_des.results.store import read_jsonl

    return list(read_jsonl(folder / "corrections.jsonl", what="corrections"))


def _dataset_config(data: Path) -> DatasetConfig:
    """The split settings of the dataset ``data`` (its manifest), so that distillation scenes
    are train scenes of that very split."""
    path = data / "manifest.json"
    if not path.is_file():
        raise ScenarioError(
            f"{path} is missing; make the folder with `gocfdr slm dataset --out {data}`",
            path="--data",
        )
    manifest = read_json_limited(path, MAX_LISTING_BYTES, "dataset manifest", expect=dict)
    return DatasetConfig(**manifest["config"])
