"""GoC's task success against every labelled baseline variant of a run, task by task.

A run whose baseline points carry ``fdr.variant`` labels (one input of the baseline swept,
e.g. the textual baseline's description resolution in ``cosim_text_coarseness``) is read
as a one-factor sensitivity: for each task the single GoC row is the reference, and each
variant's gap is GoC's success rate minus the variant's, in percentage points.
"""

from __future__ import annotations

import pandas as pd

from gocfdr_des.vocabulary import PROPOSED_FRAMEWORK

__all__ = ["row_label", "variant_gap_markdown"]


def row_label(row: pd.Series) -> str:
    """A summary row's ``fdr.variant`` label, else its framework."""
    variant = row.get("variant")
    return variant if isinstance(variant, str) and variant else str(row["framework"])


def variant_gap_markdown(summary: pd.DataFrame) -> str:
    """The table of gaps ("" when no task has one GoC row and a labelled baseline)."""
    if "variant" not in summary.columns:
        return ""
    baselines = summary[summary["framework"] != PROPOSED_FRAMEWORK]
    labelled = baselines[baselines["variant"].astype("string").fillna("").ne("")]
    tasks = sorted(labelled["task"].unique())
    goc = {
        t: g["success_rate"].iloc[0]
        for t, g in summary[summary["framework"] == PROPOSED_FRAMEWORK].groupby("task")
        if len(g) == 1
    }
    tasks = [t for t in tasks if t in goc]
    if not tasks:
        return ""
    lines = [
        "| baseline variant | "
        + " | ".join(f"{t}: success, gap (pp)" for t in tasks)
        + " | mean gap (pp) |",
        "|---|" + "---:|" * (len(tasks) + 1),
    ]
    order = list(dict.fromkeys(row_label(r) for _, r in labelled.iterrows()))
    for label in order:
        rows = labelled[labelled.apply(row_label, axis=1) == label]
        cells, gaps = [], []
        for task in tasks:
            part = rows[rows["task"] == task]
            if part.empty:
                cells.append("n/a")
                continue
            rate = float(part["success_rate"].iloc[0])
            gap = 100 * (goc[task] - rate)
            gaps.append(gap)
            cells.append(f"{rate:.0%}, {gap:+.0f}")
        mean = f"{sum(gaps) / len(gaps):+.1f}" if gaps else "n/a"
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {mean} |")
    goc_cells = " | ".join(f"{goc[t]:.0%}" for t in tasks)
    lines.append(f"| {PROPOSED_FRAMEWORK} (reference) | {goc_cells} | |")
    return "\n".join(lines) + "\n"
