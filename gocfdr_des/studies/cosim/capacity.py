"""The factory's capacity: how many robot cells one radio cell and one edge carry.

From a factory run's episode rows (one per cell and replication, :mod:`gocfdr_des.cosim.factory`):

* per point (framework, cells, bandwidth, edge GPUs, serving mode): the p95 FDR time over
  the faulted cells, the deadline misses (a fault not recovered within the deadline,
  including never detected or never recovered before the horizon), the collision rate and
  the task success rate;
* the **capacity line**: per framework, GPUs and serving mode, the largest number of cells
  at each bandwidth whose p95 FDR time meets the deadline, and every smaller factory of the
  sweep meets it too (0: not even the smallest).

A fault that is never recovered counts as an FDR time of infinity, so the p95 is the
empirical quantile with no interpolation (``inverted_cdf``).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

__all__ = [
    "capacity_figure",
    "capacity_line",
    "capacity_markdown",
    "capacity_table",
    "cell_markdown",
]

_POINT_KEYS = ["framework", "serving", "edge_gpus", "bandwidth_hz", "cells"]


def _quantile(values: np.ndarray, q: float) -> float:
    """The empirical ``q`` quantile, no interpolation (an infinite value stays one)."""
    return float(np.quantile(values, q, method="inverted_cdf")) if len(values) else math.nan


def capacity_table(episodes: pd.DataFrame) -> pd.DataFrame:
    """One row per point: episodes, success, collisions, p95 FDR and deadline misses."""
    rows = []
    for key, group in episodes.groupby(_POINT_KEYS, sort=True):
        deadline_s = float(group["deadline_s"].iloc[0])
        faulted = group[group["fault_kind"].notna()]
        fdr = faulted["fdr_s"].to_numpy(dtype=float)
        fdr = np.where(np.isnan(fdr), math.inf, fdr)  # never recovered: past every deadline
        misses = int((fdr > deadline_s).sum())
        rows.append(
            {
                **dict(zip(_POINT_KEYS, key, strict=True)),
                "episodes": len(group),
                "success_rate": float(group["success"].mean()),
                "collision_rate": float(group["collision"].mean()),
                "fdr_p95_s": _quantile(fdr, 0.95),
                "fdr_median_s": _quantile(fdr, 0.5),
                "deadline_s": deadline_s,
                "deadline_misses": misses,
                "miss_rate": misses / len(fdr) if len(fdr) else math.nan,
            }
        )
    return pd.DataFrame(rows)


def capacity_line(table: pd.DataFrame) -> pd.DataFrame:
    """Per framework, serving mode, GPUs and bandwidth: the largest factory of the sweep
    whose p95 FDR time meets the deadline, every smaller one meeting it too."""
    rows = []
    keys = ["framework", "serving", "edge_gpus", "bandwidth_hz"]
    for key, group in table.groupby(keys, sort=True):
        capacity = 0
        for _, r in group.sort_values("cells").iterrows():
            if not r["fdr_p95_s"] <= r["deadline_s"]:
                break
            capacity = int(r["cells"])
        largest = int(group["cells"].max())
        rows.append(
            {
                **dict(zip(keys, key, strict=True)),
                "capacity_cells": capacity,
                "largest_swept": largest,
                "at_least": capacity == largest,  # the sweep did not reach its limit
            }
        )
    return pd.DataFrame(rows)


def _style(table: pd.DataFrame) -> dict[tuple, dict]:
    """One colour per framework, one line style per GPU count and serving mode."""
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    frameworks = sorted(table["framework"].unique())
    variants = sorted(
        {(s, int(g)) for s, g in zip(table["serving"], table["edge_gpus"], strict=True)}
    )
    styles = ["-", "--", ":", "-."]
    return {
        (f, s, g): {
            "color": colours[frameworks.index(f) % len(colours)],
            "ls": styles[variants.index((s, g)) % len(styles)],
            "label": f"{f}, {g} GPUs, {s}",
        }
        for f in frameworks
        for s, g in variants
    }


def capacity_figure(table: pd.DataFrame, line: pd.DataFrame, path: Path) -> None:
    """p95 FDR time against cells (one panel per bandwidth; 'x' at the top: never
    recovered) and the capacity line, one colour per framework, a line style per GPUs."""
    bandwidths = sorted(table["bandwidth_hz"].unique())
    style = _style(table)
    keys = ["framework", "serving", "edge_gpus"]
    fig, axes = plt.subplots(1, len(bandwidths) + 1, figsize=(4.2 * (len(bandwidths) + 1), 3.8))
    finite = table["fdr_p95_s"].replace(math.inf, np.nan)
    top_s = 1.5 * float(np.nanmax(finite)) if finite.notna().any() else 1.0
    for ax, bandwidth in zip(axes[:-1], bandwidths, strict=False):
        for key, part in table[table["bandwidth_hz"] == bandwidth].groupby(keys, sort=True):
            part = part.sort_values("cells")
            look = style[(key[0], key[1], int(key[2]))]
            p95 = part["fdr_p95_s"]
            ax.plot(part["cells"], p95.replace(math.inf, np.nan), marker="o", **look)
            never = part[np.isinf(p95)]
            ax.plot(never["cells"], [top_s] * len(never), "x", color=look["color"], ms=8)
        ax.axhline(float(table["deadline_s"].iloc[0]), color="k", ls="--", lw=0.8)
        ax.set(title=f"uplink {bandwidth / 1e6:g} MHz", xlabel="cells", ylabel="p95 FDR time (s)")
        ax.set_yscale("log")
    ax = axes[-1]
    for key, part in line.groupby(keys, sort=True):
        part = part.sort_values("bandwidth_hz")
        look = style[(key[0], key[1], int(key[2]))]
        ax.plot(part["bandwidth_hz"] / 1e6, part["capacity_cells"], marker="s", **look)
    ax.set(title="capacity (p95 FDR within deadline)", xlabel="uplink (MHz)", ylabel="cells")
    ax.set_xscale("log")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _cell(value: float, digits: int = 1) -> str:
    if math.isnan(value):
        return "n/a"
    return "never" if math.isinf(value) else f"{value:.{digits}f}"


def capacity_markdown(table: pd.DataFrame, line: pd.DataFrame) -> str:
    """The capacity table and line as markdown."""
    deadline = float(table["deadline_s"].iloc[0])
    out = [
        f"Deadline: an FDR time of at most {deadline:g} s (`cosim.factory.deadline`). "
        "A fault never recovered before the horizon is a miss and an FDR time of infinity "
        "('never').\n",
        "| framework | serving | GPUs | uplink (MHz) | cells | episodes | success | "
        "collisions | median FDR (s) | p95 FDR (s) | deadline misses |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        out.append(
            f"| {r['framework']} | {r['serving']} | {int(r['edge_gpus'])} | "
            f"{r['bandwidth_hz'] / 1e6:g} | {int(r['cells'])} | {int(r['episodes'])} | "
            f"{r['success_rate']:.0%} | {r['collision_rate']:.0%} | "
            f"{_cell(r['fdr_median_s'])} | {_cell(r['fdr_p95_s'])} | "
            f"{int(r['deadline_misses'])} ({r['miss_rate']:.0%}) |"
        )
    out += [
        "",
        "Capacity line: the largest factory of the sweep whose p95 FDR time meets the "
        "deadline, every smaller one meeting it too ('>=': the sweep's largest).\n",
        "| framework | serving | GPUs | uplink (MHz) | capacity (cells) |",
        "|---|---|---|---|---|",
    ]
    for _, r in line.iterrows():
        mark = ">= " if r["at_least"] else ""
        out.append(
            f"| {r['framework']} | {r['serving']} | {int(r['edge_gpus'])} | "
            f"{r['bandwidth_hz'] / 1e6:g} | {mark}{int(r['capacity_cells'])} |"
        )
    return "\n".join(out) + "\n"


def cell_markdown(episodes: pd.DataFrame) -> str:
    """Per cell of the largest factory: its task, UE distance, success and FDR time, per
    framework (pooled over the other swept inputs and the replications)."""
    largest = episodes[episodes["cells"] == episodes["cells"].max()]
    out = [
        f"Per cell of the {int(largest['cells'].max())}-cell factory (pooled over bandwidths, "
        "GPUs and replications):\n",
        "| framework | cell | task | UE distance (m) | episodes | success | collisions | "
        "mean FDR (s) | unrecovered |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for (framework, cell), g in largest.groupby(["framework", "cell"], sort=True):
        faulted = g[g["fault_kind"].notna()]
        unrecovered = int(faulted["fdr_s"].isna().sum())
        mean = faulted["fdr_s"].mean()
        out.append(
            f"| {framework} | {int(cell)} | {g['task'].iloc[0]} | "
            f"{float(g['ue_distance_m'].iloc[0]):.1f} | {len(g)} | {g['success'].mean():.0%} | "
            f"{int(g['collision'].sum())} | {_cell(float(mean))} | {unrecovered} |"
        )
    return "\n".join(out) + "\n"
