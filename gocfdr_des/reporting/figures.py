"""Figures from saved results."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from gocfdr_des.stages import END_TO_END_STAGE, SCHEME_LABELS

_REGION_COLOURS = {
    "local": "#d9ead3",
    "hybrid": "#fff2cc",
    "edge": "#cfe2f3",
    "inverse_hybrid": "#f4cccc",
}
_SCHEME_COLOURS = {"local_task": "#2a7f62", "local_motion": "#c0392b", "edge": "#1f4e9c"}


def latency_vs_bandwidth(
    curves: pd.DataFrame, breakdown: pd.DataFrame, thresholds: dict, path: Path, title: str
) -> None:
    """Detection latency vs bandwidth (log axes): analytic curves, DES points, B1/B2, regions."""
    fig, ax = plt.subplots(figsize=(7.5, 5.6), dpi=150)
    group0 = curves[curves["group"] == curves["group"].min()]
    lo, hi = group0["bandwidth_hz"].min(), group0["bandwidth_hz"].max()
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
    for scheme, frame in group0.groupby("scheme", sort=False):
        ax.plot(
            frame["bandwidth_hz"] / 1e6,
            frame["latency_ms"],
            lw=1.8,
            color=_SCHEME_COLOURS.get(scheme),
            label=f"{SCHEME_LABELS.get(scheme, scheme)}",
        )
    des = breakdown[breakdown["stage"] == END_TO_END_STAGE]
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
    for name, style in (("B1_hz", "--"), ("B2_hz", ":")):
        value = thresholds.get(name)
        if value is not None and math.isfinite(value) and lo <= value <= hi:
            ax.axvline(value / 1e6, color="k", ls=style, lw=1.1)
            ax.annotate(
                f"{name[:2]} = {value / 1e6:.3g} MHz",
                (value / 1e6, 0.03),
                xycoords=("data", "axes fraction"),
                rotation=90,
                ha="right",
                va="bottom",
                fontsize=8,
            )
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
