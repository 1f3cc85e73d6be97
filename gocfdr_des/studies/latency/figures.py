"""Figures from saved results."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from gocfdr_des.studies.latency.configurations import Configuration, configurations
from gocfdr_des.studies.latency.facets import (
    MAX_COLUMNS,
    SCHEME_COLOURS,
    facet_axes,
    shared_legend,
)
from gocfdr_des.vocabulary import END_TO_END_STAGE, SCHEME_LABELS

_REGION_COLOURS = {
    "local": "#d9ead3",
    "hybrid": "#fff2cc",
    "edge": "#cfe2f3",
    "inverse_hybrid": "#f4cccc",
}
_LABEL_GAP_PT = 4.0
"""Gap between a B1/B2 line and its label (points), so the line never strikes the text."""
_NARROW_REGION = 0.03
"""A region narrower than this fraction of the log-bandwidth axis stays out of the legend
(too thin to see a colour; the B1/B2 lines and labels mark it)."""


def latency_vs_bandwidth(
    curves: pd.DataFrame,
    breakdown: pd.DataFrame,
    thresholds: dict,
    path: Path,
    title: str,
    summary: pd.DataFrame | None = None,
) -> None:
    """Write :func:`latency_figure` to ``path``."""
    fig = latency_figure(curves, breakdown, thresholds, title, summary)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def latency_figure(
    curves: pd.DataFrame,
    breakdown: pd.DataFrame,
    thresholds: dict,
    title: str,
    summary: pd.DataFrame | None = None,
) -> Any:
    """Detection latency vs bandwidth (log axes): analytic curves, DES means with their
    5-95 % band when replicated, B1/B2 and the local / hybrid / edge regions; one panel per
    configuration of the swept keys other than the bandwidth, each with its own curves,
    thresholds and points."""
    configs = configurations(thresholds)
    if len(configs) == 1:
        fig, axes = plt.subplots(figsize=(7.5, 5.6), dpi=150)
        axes = [axes]
    else:
        fig, axes = facet_axes(len(configs), (4.6, 3.9))
    for index, (ax, config) in enumerate(zip(axes, configs, strict=True)):
        _latency_panel(ax, config, curves, breakdown, summary)
        if config.label:
            ax.set_title(config.label, fontsize=8)
        if index % MAX_COLUMNS == 0:
            ax.set_ylabel("Fault-detection latency (ms)")
    if len(configs) == 1:
        axes[0].set_title(title, fontsize=10)
        axes[0].legend(
            fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, frameon=False
        )
        fig.tight_layout()
    else:
        fig.suptitle(title, fontsize=10)
        fig.tight_layout(rect=(0, shared_legend(fig, axes), 1, 1))
    return fig


def _latency_panel(
    ax: Any,
    config: Configuration,
    curves: pd.DataFrame,
    breakdown: pd.DataFrame,
    summary: pd.DataFrame | None,
) -> None:
    """One configuration's curves, regions, thresholds and DES points."""
    own = config.curve(curves)
    lo, hi = own["bandwidth_hz"].min(), own["bandwidth_hz"].max()
    _draw_regions(ax, config.thresholds, lo, hi)
    for scheme, frame in own.groupby("scheme", sort=False):
        ax.plot(
            frame["bandwidth_hz"] / 1e6,
            frame["latency_ms"],
            lw=1.8,
            color=SCHEME_COLOURS.get(scheme),
            label=f"{SCHEME_LABELS.get(scheme, scheme)}",
        )
    _draw_des(ax, config.rows(breakdown), None if summary is None else config.rows(summary))
    _draw_thresholds(ax, config.thresholds, lo, hi)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Uplink bandwidth (MHz)")
    ax.grid(True, which="both", alpha=0.3)


def _draw_regions(ax: Any, thresholds: dict, lo: float, hi: float) -> None:
    """Algorithm 1's local / hybrid / edge regions within the plotted range."""
    for region in thresholds.get("regions", []):
        start = max(region["from_hz"], lo)
        stop = min(region["to_hz"] if region["to_hz"] is not None else hi, hi)
        if stop > start:
            label = f"{region['strategy']} region"
            if math.log(stop / start) < _NARROW_REGION * math.log(hi / lo):
                label = "_nolegend_"  # too thin to see: its B1/B2 lines mark it
            ax.axvspan(
                start / 1e6,
                stop / 1e6,
                color=_REGION_COLOURS[region["strategy"]],
                alpha=0.7,
                lw=0,
                label=label,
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
                color=SCHEME_COLOURS.get(scheme),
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
            color=SCHEME_COLOURS.get(scheme),
            label=f"DES: {scheme}",
        )


def _draw_thresholds(ax: Any, thresholds: dict, lo: float, hi: float) -> None:
    """B1 and B2 as vertical lines, each labelled beside it: B1 to the left of its line, B2
    to the right, so that close thresholds never hide each other's label. A threshold
    beyond the swept band has no line; its label sits at that edge of the axes."""
    for name, style, side in (("B1_hz", "--", -1), ("B2_hz", ":", 1)):
        value = thresholds.get(name)
        if value is not None and math.isfinite(value) and not lo <= value <= hi:
            beyond = value > hi
            ax.text(
                0.98 if beyond else 0.02,
                0.97 if name == "B1_hz" else 0.90,
                f"{name[:2]} = {value / 1e6:.3g} MHz",
                transform=ax.transAxes,
                ha="right" if beyond else "left",
                va="top",
                fontsize=8,
                bbox={"boxstyle": "square,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85},
                gid=f"threshold-label-{name[:2]}",
            )
        elif value is not None and math.isfinite(value):
            ax.axvline(value / 1e6, color="k", ls=style, lw=1.1)
            # beside the line, never on it: a few points to its side, on a white ground so
            # that the curves and the grid do not cross the text
            ax.annotate(
                f"{name[:2]} = {value / 1e6:.3g} MHz",
                (value / 1e6, 0.03),
                xycoords=("data", "axes fraction"),
                xytext=(side * _LABEL_GAP_PT, 0),
                textcoords="offset points",
                rotation=90,
                rotation_mode="anchor",
                ha="left",
                va="bottom" if side < 0 else "top",
                fontsize=8,
                bbox={"boxstyle": "square,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85},
                gid=f"threshold-label-{name[:2]}",
            )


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
