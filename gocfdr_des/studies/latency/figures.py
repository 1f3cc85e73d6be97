"""Figures from saved results."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from gocfdr_des.vocabulary import END_TO_END_STAGE, SCHEME_LABELS

_REGION_COLOURS = {
    "local": "#d9ead3",
    "hybrid": "#fff2cc",
    "edge": "#cfe2f3",
    "inverse_hybrid": "#f4cccc",
}
_SCHEME_COLOURS = {"local_task": "#2a7f62", "local_motion": "#c0392b", "edge": "#1f4e9c"}
_SCHEME_STYLES = {"local_task": ("o", "-"), "local_motion": ("s", "--"), "edge": ("^", ":")}
"""Marker and line style per scheme where curves can coincide (the deadline-miss plot)."""
_DODGE = 1.04
"""Multiplicative bandwidth offset between neighbouring schemes' points (log axis)."""
_LABEL_GAP_PT = 4.0
"""Gap between a B1/B2 line and its label (points), so the line never strikes the text."""


def latency_vs_bandwidth(
    curves: pd.DataFrame,
    breakdown: pd.DataFrame,
    thresholds: dict,
    path: Path,
    title: str,
    summary: pd.DataFrame | None = None,
) -> None:
    """Detection latency vs bandwidth (log axes): analytic curves, DES means with their
    5-95 % band when replicated, B1/B2 and the local / hybrid / edge regions."""
    fig, ax = plt.subplots(figsize=(7.5, 5.6), dpi=150)
    group0 = curves[curves["group"] == curves["group"].min()]
    lo, hi = group0["bandwidth_hz"].min(), group0["bandwidth_hz"].max()
    _draw_regions(ax, thresholds, lo, hi)
    for scheme, frame in group0.groupby("scheme", sort=False):
        ax.plot(
            frame["bandwidth_hz"] / 1e6,
            frame["latency_ms"],
            lw=1.8,
            color=_SCHEME_COLOURS.get(scheme),
            label=f"{SCHEME_LABELS.get(scheme, scheme)}",
        )
    _draw_des(ax, breakdown, summary)
    _draw_thresholds(ax, thresholds, lo, hi)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Uplink bandwidth (MHz)")
    ax.set_ylabel("Fault-detection latency (ms)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, frameon=False)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def _draw_regions(ax: Any, thresholds: dict, lo: float, hi: float) -> None:
    """Algorithm 1's local / hybrid / edge regions within the plotted range."""
    for region in thresholds.get("regions", []):
        start = max(region["from_hz"], lo)
        stop = min(region["to_hz"] if region["to_hz"] is not None else hi, hi)
        if stop > start:
            ax.axvspan(
                start / 1e6,
                stop / 1e6,
                color=_REGION_COLOURS[region["strategy"]],
                alpha=0.7,
                lw=0,
                label=f"{region['strategy']} region",
            )


def _draw_des(ax: Any, breakdown: pd.DataFrame, summary: pd.DataFrame | None) -> None:
    """The DES: its 5-95 % bands when replicated, then its means."""
    des = breakdown[breakdown["stage"] == END_TO_END_STAGE]
    if summary is not None and "p5_ms" in summary and "p95_ms" in summary:
        ends = summary[(summary["stage"] == END_TO_END_STAGE) & (summary["samples"] > 1)]
        for scheme, frame in ends.groupby("scheme", sort=False):
            frame = frame.sort_values("bandwidth_hz")
            ax.fill_between(
                frame["bandwidth_hz"] / 1e6,
                frame["p5_ms"],
                frame["p95_ms"],
                color=_SCHEME_COLOURS.get(scheme),
                alpha=0.18,
                lw=0,
                label=f"DES 5-95 %: {scheme}",
            )
    for scheme, frame in des.groupby("scheme", sort=False):
        ax.plot(
            frame["bandwidth_hz"] / 1e6,
            frame["latency_ms"],
            "o",
            ms=5,
            mfc="white",
            color=_SCHEME_COLOURS.get(scheme),
            label=f"DES: {scheme}",
        )


def _draw_thresholds(ax: Any, thresholds: dict, lo: float, hi: float) -> None:
    """B1 and B2 as vertical lines, each labelled beside it."""
    for name, style in (("B1_hz", "--"), ("B2_hz", ":")):
        value = thresholds.get(name)
        if value is not None and math.isfinite(value) and lo <= value <= hi:
            ax.axvline(value / 1e6, color="k", ls=style, lw=1.1)
            # beside the line, never on it: a few points to its left, on a white ground so
            # that the curves and the grid do not cross the text
            ax.annotate(
                f"{name[:2]} = {value / 1e6:.3g} MHz",
                (value / 1e6, 0.03),
                xycoords=("data", "axes fraction"),
                xytext=(-_LABEL_GAP_PT, 0),
                textcoords="offset points",
                rotation=90,
                rotation_mode="anchor",
                ha="left",
                va="bottom",
                fontsize=8,
                bbox={"boxstyle": "square,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85},
                gid=f"threshold-label-{name[:2]}",
            )


def _select_points(points: list[int], limit: int = 5) -> list[int]:
    if len(points) <= limit:
        return points
    idx = np.unique(np.linspace(0, len(points) - 1, limit).round().astype(int))
    return [points[i] for i in idx]


def latency_cdf(samples: pd.DataFrame, path: Path, title: str) -> bool:
    """Empirical CDF of end-to-end detection latency, one panel per scheme, a few bandwidths."""
    ends = samples[samples["stage"] == END_TO_END_STAGE]
    if ends.empty:
        return False
    schemes = list(dict.fromkeys(ends["scheme"]))
    fig, axes = plt.subplots(
        1, len(schemes), figsize=(3.4 * len(schemes), 3.4), dpi=150, sharey=True, squeeze=False
    )
    bandwidth_of = ends.groupby("point")["bandwidth_hz"].first()
    chosen = _select_points(sorted(bandwidth_of.index, key=bandwidth_of.get))
    for ax, scheme in zip(axes[0], schemes, strict=True):
        values_all = ends.loc[ends["scheme"] == scheme, "latency_ms"]
        if values_all.min() > 0 and values_all.max() / values_all.min() > 4:
            ax.set_xscale("log")
        for point in chosen:
            values = np.sort(
                ends[(ends["scheme"] == scheme) & (ends["point"] == point)]["latency_ms"].to_numpy()
            )
            if len(values):
                ax.step(
                    values,
                    np.arange(1, len(values) + 1) / len(values),
                    where="post",
                    label=f"{bandwidth_of[point] / 1e6:.3g} MHz",
                )
        ax.set_title(SCHEME_LABELS.get(scheme, scheme), fontsize=8)
        ax.set_xlabel("Detection latency (ms)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("CDF")
    axes[0][-1].legend(fontsize=7, loc="lower right")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return True


def deadline_miss_vs_bandwidth(summary: pd.DataFrame, path: Path, title: str) -> bool:
    """P(detection latency > deadline) against bandwidth with Wilson intervals."""
    ends = summary[summary["stage"] == END_TO_END_STAGE]
    if ends["bandwidth_hz"].nunique() < 2:
        return False
    fig, ax = plt.subplots(figsize=(7.0, 4.0), dpi=150)
    groups = list(ends.groupby("scheme", sort=False))
    for index, (scheme, frame) in enumerate(groups):
        frame = frame.sort_values("bandwidth_hz")
        p = frame["deadline_miss_p"].to_numpy()
        err = np.vstack([p - frame["deadline_miss_ci_low"], frame["deadline_miss_ci_high"] - p])
        marker, style = _SCHEME_STYLES.get(scheme, ("o", "-"))
        # schemes often share a probability (0 or 1): each gets its own marker and line style
        # and a small multiplicative x offset, so that no curve hides another
        dodge = _DODGE ** (index - (len(groups) - 1) / 2)
        ax.errorbar(
            frame["bandwidth_hz"] / 1e6 * dodge,
            p,
            yerr=err,
            marker=marker,
            ls=style,
            ms=4.5,
            mfc="white",
            mew=1.2,
            lw=1.4,
            capsize=2,
            color=_SCHEME_COLOURS.get(scheme),
            label=SCHEME_LABELS.get(scheme, scheme),
        )
    deadline = ends["deadline_ms"].iloc[0]
    ax.set_xscale("log")
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("Uplink bandwidth (MHz)")
    ax.set_ylabel(f"P(detection latency > {deadline:g} ms)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(
        fontsize=7,
        title="points offset slightly in bandwidth to stay visible",
        title_fontsize=6,
        framealpha=0.9,
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return True


def online_timeline(
    windows: pd.DataFrame, threshold_hz: float | None, path: Path, title: str
) -> None:
    """Replication 0: true and estimated bandwidth, and the scheme each policy chose."""
    first = windows[(windows["replication"] == 0) & (windows["point"] == windows["point"].min())]
    fig, (ax, ax2) = plt.subplots(
        2, 1, figsize=(7.5, 4.8), dpi=150, sharex=True, gridspec_kw={"height_ratios": [3, 1.3]}
    )
    oracle = first[first["scheme"] == "oracle"]
    adaptive = first[first["scheme"] == "adaptive"]
    ax.step(
        oracle["time_s"],
        oracle["true_bandwidth_hz"] / 1e6,
        where="post",
        color="k",
        lw=1.5,
        label="true bandwidth",
    )
    ax.plot(
        adaptive["time_s"],
        adaptive["estimated_bandwidth_hz"] / 1e6,
        "o-",
        ms=2.5,
        lw=1,
        color="#c0392b",
        label="EWMA estimate (adaptive)",
    )
    if threshold_hz is not None and math.isfinite(threshold_hz):
        ax.axhline(threshold_hz / 1e6, color="#1f4e9c", ls="--", lw=1, label="threshold")
    ax.set_yscale("log")
    ax.set_ylabel("Bandwidth (MHz)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title, fontsize=10)
    for offset, (policy, frame) in enumerate((("oracle", oracle), ("adaptive", adaptive))):
        is_edge = (frame["chosen_scheme"] == "edge").astype(float) + offset * 1.5
        ax2.step(frame["time_s"], is_edge, where="post", label=policy)
    ax2.set_yticks(
        [0, 1, 1.5, 2.5],
        ["oracle: local", "oracle: edge", "adaptive: local", "adaptive: edge"],
        fontsize=7,
    )
    ax2.set_xlabel("Time (s)")
    ax2.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
