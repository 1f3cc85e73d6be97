"""A recovery model against the teacher on the same episodes (reads results only).

Points that differ only in ``cosim.recovery_model`` run the same replications on the same
named random streams, so replication ``r`` of the model's point and of the teacher's point
start from the same scene, fault and fault time: their outcomes are paired. The exact
McNemar test (a two-sided binomial test of the discordant pairs at 1/2) compares the two
success rates on those pairs; it uses what the pairing gives, where Fisher's test on the two
rates would not.
"""

from __future__ import annotations

from typing import Any

import pandas as pd
from scipy.stats import binomtest

__all__ = ["PAIR_KEYS", "paired_markdown", "paired_outcomes"]

PAIR_KEYS = ["framework", "task", "level", "replication"]
"""What makes two episodes the same draw in points that differ by the recovery model."""
MODEL_COLUMN = "cosim.recovery_model"


def paired_outcomes(episodes: pd.DataFrame) -> pd.DataFrame:
    """Per framework and task, then pooled (task ``all``): the episodes paired, successes of
    the model and of the teacher, the discordant counts and the exact McNemar p-value;
    empty unless the points differ only by the swept ``cosim.recovery_model``."""
    if MODEL_COLUMN not in episodes.columns:
        return pd.DataFrame()
    named = episodes[MODEL_COLUMN].notna()
    model, teacher = episodes[named], episodes[~named]
    if model.empty or teacher.empty:
        return pd.DataFrame()
    if model.duplicated(PAIR_KEYS).any() or teacher.duplicated(PAIR_KEYS).any():
        return pd.DataFrame()  # another swept key: which pair is meant is not defined
    pairs = model.merge(teacher, on=PAIR_KEYS, suffixes=("_model", "_teacher"))
    if pairs.empty:
        return pd.DataFrame()
    rows = [
        _row(framework, task, group, str(group[f"{MODEL_COLUMN}_model"].iloc[0]))
        for (framework, task), group in pairs.groupby(["framework", "task"], sort=True)
    ]
    for framework, group in pairs.groupby("framework", sort=True):
        rows.append(_row(framework, "all", group, str(group[f"{MODEL_COLUMN}_model"].iloc[0])))
    return pd.DataFrame(rows)


def _row(framework: str, task: str, pairs: pd.DataFrame, model: str) -> dict[str, Any]:
    by_model = pairs["success_model"].astype(bool)
    by_teacher = pairs["success_teacher"].astype(bool)
    only_model = int((by_model & ~by_teacher).sum())
    only_teacher = int((~by_model & by_teacher).sum())
    discordant = only_model + only_teacher
    p_value = binomtest(only_model, discordant, 0.5).pvalue if discordant else 1.0
    return {
        "framework": framework,
        "task": task,
        "model": model,
        "pairs": len(pairs),
        "model_successes": int(by_model.sum()),
        "teacher_successes": int(by_teacher.sum()),
        "both": int((by_model & by_teacher).sum()),
        "only_model": only_model,
        "only_teacher": only_teacher,
        "neither": int((~by_model & ~by_teacher).sum()),
        "mcnemar_p": float(p_value),
        "model_invalid": int(pd.to_numeric(pairs["model_invalid_model"]).sum()),
        "model_calls": int(pd.to_numeric(pairs["model_calls_model"]).sum()),
    }


def paired_markdown(table: pd.DataFrame) -> str:
    """The paired table as Markdown ("" when there is none)."""
    if table.empty:
        return ""
    lines = [
        "| framework | task | pairs | model | teacher | both | only model | only teacher | "
        "neither | McNemar p | invalid answers / calls |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for _, r in table.iterrows():
        n = int(r["pairs"])
        lines.append(
            f"| {r['framework']} | {r['task']} | {n} | {int(r['model_successes'])} "
            f"({r['model_successes'] / n:.0%}) | {int(r['teacher_successes'])} "
            f"({r['teacher_successes'] / n:.0%}) | {int(r['both'])} | {int(r['only_model'])} | "
            f"{int(r['only_teacher'])} | {int(r['neither'])} | {r['mcnemar_p']:.2g} | "
            f"{int(r['model_invalid'])}/{int(r['model_calls'])} |"
        )
    return "\n".join(lines) + "\n"
