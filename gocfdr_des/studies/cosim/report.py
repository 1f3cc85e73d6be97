"""The co-simulation report from a run directory's saved files only."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from gocfdr_des.errors import ScenarioError
from gocfdr_des.results import files, store
from gocfdr_des.results.provenance import overrides_note, paper_warning


def _f(value: object, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and (math.isnan(value))):
        return "n/a"
    return f"{float(value):.{digits}f}"


def summary_markdown(summary: pd.DataFrame) -> str:
    lines = [
        "| framework | task | level | success | 95 % CI | collisions | detected | "
        "FDR (s) [95 % CI] | detection (s) | stop (s) | t_exe (s) | rounds |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in summary.sort_values(["level", "task", "framework"]).iterrows():
        label = (
            r["variant"] if isinstance(r.get("variant"), str) and r["variant"] else r["framework"]
        )
        ci = " [n/a]"  # no interval from fewer than two episodes
        if not pd.isna(r.get("fdr_ci_low_s", math.nan)) and math.isfinite(r["fdr_ci_low_s"]):
            ci = f" [{r['fdr_ci_low_s']:.2f}, {r['fdr_ci_high_s']:.2f}]"
        success_ci = "n/a"
        if int(r["episodes"]) > 1:
            success_ci = f"[{r['success_low']:.0%}, {r['success_high']:.0%}]"
        lines.append(
            f"| {label} | {r['task']} | {r['level']} | {int(r['successes'])}/"
            f"{int(r['episodes'])} ({r['success_rate']:.0%}) | {success_ci} | "
            f"{int(r['collisions'])} | {int(r['detected'])} | "
            f"{_f(r.get('fdr_mean_s'))}{ci} | {_f(r.get('detection_mean_s'), 3)} | "
            f"{_f(r.get('stop_mean_s'), 3)} | {_f(r.get('execution_mean_s'))} | "
            f"{_f(r.get('rounds_mean'))} |"
        )
    return "\n".join(lines) + "\n"


def success_comparison(summary: pd.DataFrame, claims: list[dict]) -> str:
    """GoC's success rate minus each baseline's, per task, next to the published claim."""
    lines = ["| level | GoC against | this model (points, per task) | paper |", "|---|---|---|---|"]
    for item in claims:
        level, baseline = item["level"], item["baseline"]
        part = summary[summary["level"] == level]
        diffs = []
        for task, group in part.groupby("task"):
            goc = group[group["framework"] == "goc"]["success_rate"]
            base = group[group["framework"] == baseline]["success_rate"]
            if len(goc) and len(base):
                diffs.append(f"{task} {100 * (goc.iloc[0] - base.iloc[0]):+.0f}")
        if diffs:
            lines.append(f"| {level} | {baseline} | {', '.join(diffs)} | {item['claim']} |")
    return "\n".join(lines) + "\n" if len(lines) > 2 else ""


def figure(summary: pd.DataFrame, path: Path, title: str) -> None:
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), dpi=150)
    part = summary.sort_values(["task", "framework"])
    labels = [
        f"{r['framework'].replace('_constraint', '')}\n{r['task'].split('_')[0]}"
        for _, r in part.iterrows()
    ]
    x = range(len(part))
    low = (part["success_rate"] - part["success_low"]).clip(lower=0)
    high = (part["success_high"] - part["success_rate"]).clip(lower=0)
    left.bar(x, part["success_rate"], yerr=[low, high], capsize=2, color="#4c72b0")
    left.set_ylim(0, 1.05)
    left.set_ylabel("task success rate (Wilson 95 % CI)")
    left.set_xticks(list(x), labels, fontsize=7)
    fdr = part.get("fdr_mean_s", pd.Series([math.nan] * len(part))).fillna(0.0)
    right.bar(x, fdr, color="#c44e52")
    right.set_ylabel("mean FDR time (s, simulation)")
    right.set_xticks(list(x), labels, fontsize=7)
    for ax in (left, right):
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def write_cosim_reports(out_dir: str | Path) -> Path:
    runs = store.RunStore(out_dir)
    for name in (files.COSIM_SUMMARY_CSV, files.COSIM_EPISODES_CSV, files.MANIFEST_JSON):
        if not runs.exists(name):
            raise ScenarioError(
                f"not a complete co-simulation run directory: missing {name}", source=str(out_dir)
            )
    manifest = runs.json(files.MANIFEST_JSON)
    summary = runs.table(files.COSIM_SUMMARY_CSV)
    episodes = runs.table(files.COSIM_EPISODES_CSV)
    name = manifest["scenario"]
    figure(summary, runs.path(files.COSIM_PNG), f"{name}: success and FDR time (MuJoCo)")
    media_dir = Path(out_dir) / files.MEDIA_DIR
    media = sorted(media_dir.glob("*")) if media_dir.is_dir() else []
    sections = [
        f"# {name}\n",
        f"{manifest['description']}\n",
        f"Scenario `{manifest['source']}`, {manifest['points']} point(s), "
        f"{len(episodes)} MuJoCo episodes, seed {manifest['seed']}. Every episode runs the "
        "task in physics with one injected fault; the framework's detection, transmission "
        "and inference take their modelled time while the robot keeps moving, and the "
        "recovery motion runs in physics. FDR time is simulation time from the fault to the "
        "end of the recovery motion; success is the task's success check after the plan "
        "(and no robot-human contact).\n",
        overrides_note(manifest),
        "## Success and FDR time\n",
        summary_markdown(summary),
        f"![success]({files.COSIM_PNG})\n",
    ]
    claims = (
        runs.json(files.REFERENCE_JSON).get("success_claims", [])
        if runs.exists(files.REFERENCE_JSON)
        else []
    )
    comparison = success_comparison(summary, claims)
    if comparison:
        sections += [
            "## Success rate against the paper's statements\n",
            "Difference of GoC's success rate from the baseline's, in percentage "
            "points, per task; the paper column quotes Sec. V-B/V-C.\n",
            paper_warning(manifest),
            comparison,
        ]
    failures = episodes[~episodes["success"].astype(bool)]
    if len(failures):
        reasons = failures["reasons"].fillna("").str.split("; ").explode().value_counts()
        sections += [
            "## Why episodes failed\n",
            "\n".join(f"- {count} x {reason}" for reason, count in reasons.items() if reason)
            + "\n",
        ]
    if media:
        sections.append("## Rendered episodes (replication 0)\n")
        for path in media:
            rel = f"{files.MEDIA_DIR}/{path.name}"
            sections.append(
                f"![{path.stem}]({rel})"
                if path.suffix == ".png"
                else f"- animation: [{path.name}]({rel})"
            )
        sections.append("")
    sections.append(
        "Wall-clock figures (the real-time factor of the co-simulation) are measurements of "
        "the machine, not results: `gocfdr bench` prints them (reports/BENCHMARKS.md).\n"
    )
    runs.write_text(files.REPORT_MD, "\n".join(s for s in sections if s))  # "" = no section
    return runs.path(files.REPORT_MD)
