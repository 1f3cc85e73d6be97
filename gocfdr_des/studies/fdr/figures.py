"""FDR figures from saved results: stacked category bars and a Gantt chart of one fault."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from gocfdr_des.vocabulary import FDR_CATEGORIES

CATEGORY_COLOURS = {
    "detection": "#4c72b0",
    "transmission": "#dd8452",
    "queueing": "#8c8c8c",
    "inference": "#c44e52",
    "digital_twin": "#55a868",
    "execution": "#937860",
    "parallel": "#d0d0d0",
}


def row_label(row: pd.Series) -> str:
    variant = row.get("variant")
    if isinstance(variant, str) and variant:
        return variant
    return str(row["framework"]).replace("_constraint", "")


_BAR_IN = 0.45
"""Width per bar (inches): wide enough for the category stack and the rotated label."""
_FLAT_NAME_CHARS = 8
"""Bar names up to this long fit under a bar written flat (7 pt); longer ones stand upright."""
_GROUP_GAP = 0.7
"""Gap between two (task, fault type) groups, in bar widths."""


def _bar_positions(part: pd.DataFrame) -> tuple[list[float], list[tuple[float, float, str]]]:
    """x of each bar (groups of one task and fault type, a gap between groups) and each
    group's (first x, last x, label)."""
    xs: list[float] = []
    groups: list[tuple[float, float, str]] = []
    x = 0.0
    for (task, fault_type), group in part.groupby(["task", "fault_type"], sort=False):
        first = x
        for _ in range(len(group)):
            xs.append(x)
            x += 1.0
        groups.append(
            (first, x - 1.0, f"{str(task).split('_')[0]}\n{str(fault_type).replace('_', ' ')}")
        )
        x += _GROUP_GAP
    return xs, groups


def stacked_breakdown(summary: pd.DataFrame, path: Path, title: str) -> None:
    """Mean FDR time per point as stacked categories; one panel per fault level, bars grouped
    by task and fault type (the group named above its bars, each bar's framework or variant
    under it), error bars the 95 % CI of the mean FDR time; the legend below the panels."""
    levels = [lv for lv in ("task", "motion") if lv in set(summary["level"])]
    parts = [
        summary[summary["level"] == level].sort_values(["task", "fault_type", "point"])
        for level in levels
    ]
    widths = [
        max(4.5, _BAR_IN * len(part) + 0.35 * part.groupby(["task", "fault_type"]).ngroups + 1.2)
        for part in parts
    ]
    fig, axes = plt.subplots(
        1,
        len(levels),
        figsize=(sum(widths), 5.4),
        dpi=150,
        squeeze=False,
        gridspec_kw={"width_ratios": widths},
    )
    for ax, level, part in zip(axes[0], levels, parts, strict=True):
        x, groups = _bar_positions(part)
        tops = _stacked_bars(ax, part, x)
        _label_panel(ax, part, level, (x, groups), tops)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(
        handles,
        labels,
        fontsize=7,
        ncol=len(labels),
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        frameon=False,
    )
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def _stacked_bars(ax: Any, part: pd.DataFrame, x: list[float]) -> list[float]:
    """One panel's stacked category bars at ``x`` with the CI of the mean FDR time; the bar
    tops."""
    bottoms = [0.0] * len(part)
    for category in FDR_CATEGORIES:
        values = part[f"{category}_mean_s"].fillna(0.0).to_list()
        ax.bar(
            x,
            values,
            bottom=bottoms,
            color=CATEGORY_COLOURS[category],
            label=category.replace("_", " "),
            width=0.8,
        )
        bottoms = [b + v for b, v in zip(bottoms, values, strict=True)]
    tops = list(bottoms)
    if "fdr_ci_low_s" in part:
        # one replication has no interval (NaN or infinite bounds): no bar drawn
        ci_low_s = part["fdr_ci_low_s"].where(np.isfinite(part["fdr_ci_low_s"]))
        ci_high_s = part["fdr_ci_high_s"].where(np.isfinite(part["fdr_ci_high_s"]))
        low = (part["fdr_mean_s"] - ci_low_s).fillna(0.0)
        high = (ci_high_s - part["fdr_mean_s"]).fillna(0.0)
        ax.errorbar(
            x,
            part["fdr_mean_s"],
            yerr=[low, high],
            fmt="none",
            ecolor="black",
            capsize=2,
            lw=0.8,
        )
        tops = [max(t, float(h)) for t, h in zip(tops, ci_high_s.fillna(0.0), strict=True)]
    return tops


def _label_panel(
    ax: Any, part: pd.DataFrame, level: str, positions: tuple, tops: list[float]
) -> None:
    """Group names inside the panel's top, bar names under it, axes and title
    (``positions``: the bars' x and groups of :func:`_bar_positions`)."""
    x, groups = positions
    # headroom for the group names, written inside the top of the panel
    ax.set_ylim(0, max([*tops, 1e-9]) * 1.22)
    for index, (first, last, label) in enumerate(groups):
        ax.annotate(
            label,
            ((first + last) / 2, 0.985),
            xycoords=("data", "axes fraction"),
            ha="center",
            va="top",
            fontsize=7,
        )
        if index:
            ax.axvline(first - (1 + _GROUP_GAP) / 2, color="0.6", lw=0.6, ls="-")
    names = [row_label(row) for _, row in part.iterrows()]
    # a name longer than a bar is wide stands upright, so that neighbours never overlap
    upright = max(len(n) for n in names) > _FLAT_NAME_CHARS
    ax.set_xticks(x, names, fontsize=7, rotation=90 if upright else 0)
    ax.set_xlim(-0.7, x[-1] + 0.7)
    ax.set_ylabel("mean FDR time (s)")
    ax.set_title(f"{level}-level faults")
    ax.grid(axis="y", alpha=0.3)


def gantt(trace: pd.DataFrame, path: Path, title: str) -> bool:
    """One fault per (framework/variant, level): its stages from the fault (t = 0) to the end
    of the recovery motion, coloured by category; the stop command in grey."""
    if trace.empty:
        return False
    first = trace.sort_values("point").groupby(["point"], sort=True).head(10**6)
    keys = first.drop_duplicates("point").sort_values(["level", "task", "fault_type", "point"])
    # one point per (label, level): the first task and fault type
    chosen = []
    seen: set[tuple[str, str]] = set()
    for _, row in keys.iterrows():
        key = (row_label(row), row["level"])
        if key not in seen:
            seen.add(key)
            chosen.append(row["point"])
    fig, ax = plt.subplots(figsize=(9, 0.55 * len(chosen) + 1.4), dpi=150)
    for y, point in enumerate(chosen):
        part = first[
            (first["point"] == point)
            & (first["fault_index"] == first[first["point"] == point]["fault_index"].min())
        ]
        origin = float(part["fault_time_s"].iloc[0])
        for _, s in part.iterrows():
            colour = CATEGORY_COLOURS.get(s["category"], "#cccccc")
            height = 0.3 if s["category"] == "parallel" else 0.7
            offset = 0.35 if s["category"] == "parallel" else 0.0
            ax.barh(
                y + offset,
                s["end_s"] - s["start_s"],
                left=s["start_s"] - origin,
                height=height,
                color=colour,
                edgecolor="white",
                linewidth=0.3,
            )
        row = part.iloc[0]
        ax.text(
            -0.02,
            y,
            f"{row_label(row)} | {row['level']} | {row['task']}",
            ha="right",
            va="center",
            fontsize=7,
            transform=ax.get_yaxis_transform(),
        )
    ax.set_yticks([])
    ax.set_xlabel("time since the fault (s)")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in CATEGORY_COLOURS.values()]
    ax.legend(
        handles,
        [k.replace("_", " ") for k in CATEGORY_COLOURS],
        fontsize=7,
        ncol=7,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.18 if len(chosen) > 3 else -0.3),
    )
    ax.set_title(title, fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.subplots_adjust(left=0.36)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return True
