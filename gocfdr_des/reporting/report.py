"""The human report of a run directory, built only from the files the run saved."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from gocfdr_des.reporting.figures import latency_vs_bandwidth
from gocfdr_des.reporting.tables import (
    breakdown_latex,
    breakdown_markdown,
    comparison_frame,
    comparison_markdown,
    format_hz,
    markdown_table,
)
from gocfdr_des.results import store
from gocfdr_des.stages import END_TO_END_STAGE

FIGURE_PNG = "detection_latency_vs_bandwidth.png"
REPORT_MD = "report.md"
BREAKDOWN_MD = "breakdown.md"
BREAKDOWN_TEX = "breakdown.tex"
COMPARISON_CSV = "comparison.csv"

ASSUMPTIONS = """\
- The uplink runs at the Shannon rate of the **mean** SNR, `SNR = P E[g] / (PL sigma^2)`
  (Sec. III-D); fading enters only through `E[g] = Omega`. Noise is
  `N0 + 10 log10(B) + NF`, so it grows with bandwidth (Table I's -114 dBm is the 1 MHz value).
- Stage costs are the profiled constants of the hardware profiles; the UE runs one stage
  at a time, the edge server runs up to `servers` jobs at once.
- Detection latency runs from the fault to the end of detection of the first frame captured
  at or after the fault that the pipeline accepts. `frame_wait` is the time from the fault to
  that capture, `queueing` the time the frame waited for admission and resources.
- GoC uplinks its representation only for the frame that shows the fault (Sec. III-C); the
  edge scheme uplinks every accepted frame. Edge-point extraction runs only for that frame.
- Representation sizes are computed from the scenario (see the payload table); the 3D-SG
  size is the byte length of the serialized example scene.
- B1 / B2 solve `t_edge(B) = t_local(B)` for motion- / task-level faults by Brent's method
  on log-bandwidth; Algorithm 1 is applied per fault level.
"""


def _payload_table(breakdown: pd.DataFrame) -> str:
    uplinks = breakdown[breakdown["stage"] == "uplink"].drop_duplicates("representation")
    rows = [
        [
            str(r["representation"]),
            f"{int(r['payload_bytes']):,}",
            f"{r['payload_bytes'] * 8 / 1e6:.4g}",
        ]
        for r in uplinks.to_dict("records")
    ]
    return markdown_table(["Representation", "Payload (bytes)", "Payload (Mbit)"], rows)


def _budget_table(budget: pd.DataFrame) -> str:
    rows = [
        [
            format_hz(r["bandwidth_hz"]),
            f"{r['path_loss_db']:.2f}",
            f"{r['rx_power_dbm']:.2f}",
            f"{r['noise_power_dbm']:.2f}",
            f"{r['snr_db']:.2f}",
            f"{r['spectral_efficiency_bps_per_hz']:.3f}",
            f"{r['rate_bps'] / 1e6:.2f}",
        ]
        for r in budget.to_dict("records")
    ]
    header = [
        "Bandwidth",
        "Path loss (dB)",
        "Rx power (dBm)",
        "Noise (dBm)",
        "SNR (dB)",
        "Spectral eff. (bit/s/Hz)",
        "Rate (Mbit/s)",
    ]
    return markdown_table(header, rows)


def _thresholds_section(thresholds: dict) -> str:
    if "B1_hz" not in thresholds:
        return "Threshold search is disabled in this scenario.\n"
    lines = [
        f"- **B1** (local motion-level = edge): {format_hz(thresholds['B1_hz'])} "
        f"({thresholds['B1_note']})",
        f"- **B2** (local task-level = edge): {format_hz(thresholds['B2_hz'])} "
        f"({thresholds['B2_note']})",
        "",
    ]
    rows = [
        [
            format_hz(r["from_hz"]) if r["from_hz"] else "0",
            format_hz(r["to_hz"]) if r["to_hz"] is not None else "inf",
            r["strategy"],
            r["task_level"],
            r["motion_level"],
        ]
        for r in thresholds["regions"]
    ]
    lines.append(
        markdown_table(["From", "To", "Strategy", "Task-level faults", "Motion-level faults"], rows)
    )
    if len(thresholds.get("groups", [])) > 1:
        lines.append("\nPer configuration of the non-bandwidth swept keys:\n")
        rows = [
            [
                ", ".join(f"{k}={v}" for k, v in g["overrides"].items()) or "(base)",
                format_hz(g.get("B1_hz")),
                format_hz(g.get("B2_hz")),
            ]
            for g in thresholds["groups"]
        ]
        lines.append(markdown_table(["Configuration", "B1", "B2"], rows))
    return "\n".join(lines) + "\n"


def _frames_table(breakdown: pd.DataFrame) -> str:
    ends = breakdown[breakdown["stage"] == END_TO_END_STAGE]
    rows = [
        [
            format_hz(r["bandwidth_hz"]),
            r["scheme"],
            str(r["frames_captured"]),
            str(r["frames_dropped"]),
            str(r["detecting_frame"]),
            f"{r['latency_ms']:.2f}",
            f"{r['analytic_ms']:.2f}",
        ]
        for r in ends.to_dict("records")
    ]
    header = [
        "Bandwidth",
        "Scheme",
        "Frames captured",
        "Frames dropped",
        "Detecting frame",
        "DES end-to-end (ms)",
        "Analytic (ms)",
    ]
    return markdown_table(header, rows)


def write_reports(out_dir: str | Path) -> Path:
    """Write breakdown.md/.tex, comparison.csv, the figure and report.md into ``out_dir``."""
    runs = store.RunStore(out_dir)
    breakdown = runs.table(store.BREAKDOWN_CSV)
    breakdown["representation"] = breakdown["representation"].where(
        breakdown["representation"].notna(), None
    )
    thresholds = runs.json(store.THRESHOLDS_JSON)
    for key in ("B1_hz", "B2_hz"):
        if key in thresholds and thresholds[key] is None:
            thresholds[key] = math.inf
    manifest = runs.json(store.MANIFEST_JSON)
    curves = runs.table(store.CURVES_CSV)
    budget = runs.table(store.LINK_BUDGET_CSV)

    table_md = breakdown_markdown(breakdown)
    runs.write_text(BREAKDOWN_MD, table_md)
    runs.write_text(BREAKDOWN_TEX, breakdown_latex(breakdown))
    latency_vs_bandwidth(
        curves,
        breakdown,
        thresholds,
        runs.path(FIGURE_PNG),
        title=f"{manifest['scenario']}: detection latency vs bandwidth",
    )

    sections = [
        f"# {manifest['scenario']}\n",
        f"{manifest['description']}\n",
        f"Scenario `{manifest['source']}`, {manifest['points']} sweep point(s), seed "
        f"{manifest['seed']}, config hash `{manifest['config_hash']}`, gocfdr-des "
        f"{manifest['package_version']} (commit `{manifest['git_commit'] or 'unknown'}`).\n",
        "## Uplink budget\n",
        _budget_table(budget) + "\n",
        "## Payloads\n",
        _payload_table(breakdown) + "\n",
        "## Detection latency breakdown\n",
        table_md,
        "## Offloading thresholds and Algorithm 1\n",
        _thresholds_section(thresholds),
        f"![detection latency vs bandwidth]({FIGURE_PNG})\n",
        "Lines: analytic model; markers: DES runs of the sweep points.\n",
        "## Frames\n",
        _frames_table(breakdown) + "\n",
    ]
    if runs.exists(store.REFERENCE_JSON):
        reference = runs.json(store.REFERENCE_JSON)
        comparison = comparison_frame(breakdown, reference, thresholds)
        runs.write_table(COMPARISON_CSV, comparison)
        sections += [
            "## Comparison with the paper\n",
            f"Published values from {reference['source']}; the model column is computed by "
            "this run.\n",
            comparison_markdown(comparison) + "\n",
        ]
    sections += ["## Model assumptions\n", ASSUMPTIONS]
    path = runs.path(REPORT_MD)
    runs.write_text(REPORT_MD, "\n".join(sections))
    return path
