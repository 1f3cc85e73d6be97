"""The co-simulation report from a run directory's saved files only."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from gocfdr_des.errors import ScenarioError
from gocfdr_des.results import files, store
from gocfdr_des.results.paired import paired_markdown, paired_outcomes
from gocfdr_des.results.provenance import environment_section, overrides_note, paper_warning
from gocfdr_des.studies.cosim.false_alarm_table import false_alarm_markdown
from gocfdr_des.studies.cosim.reconcile import reconciliation_markdown
from gocfdr_des.studies.cosim.variant_gaps import row_label, variant_gap_markdown
from gocfdr_des.vocabulary import PROPOSED_FRAMEWORK, recovery_information_source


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
        label = row_label(r)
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


def success_comparison(summary: pd.DataFrame, claims: list[dict], information: str) -> str:
    """GoC's success rate minus each baseline's, per task, next to the published claim, with
    what each side's task-level recovery planner sees (``cosim.recovery_information``)."""
    lines = [
        "| level | GoC against | recovery planners see (GoC / baseline) | "
        "this model (points, per task) | paper |",
        "|---|---|---|---|---|",
    ]
    for item in claims:
        level, baseline = item["level"], item["baseline"]
        part = summary[summary["level"] == level]
        diffs = []
        for task, group in part.groupby("task"):
            goc = group[group["framework"] == PROPOSED_FRAMEWORK]["success_rate"]
            base = group[group["framework"] == baseline]["success_rate"]
            if len(goc) and len(base):
                diffs.append(f"{task} {100 * (goc.iloc[0] - base.iloc[0]):+.0f}")
        if diffs:
            seen = (
                f"{recovery_information_source(PROPOSED_FRAMEWORK, information)} / "
                f"{recovery_information_source(baseline, information)}"
                if level == "task"
                else "the physics state (waypoint replanner, every framework)"
            )
            lines.append(
                f"| {level} | {baseline} | {seen} | {', '.join(diffs)} | {item['claim']} |"
            )
    return "\n".join(lines) + "\n" if len(lines) > 2 else ""


def fdr_bars(part: pd.DataFrame) -> tuple[pd.Series, list[pd.Series]]:
    """Mean FDR time per row (0 where no fault was recovered) and the lower / upper error-bar
    lengths from the saved Student-t interval (0 where it is undefined: one episode, none)."""
    nan = pd.Series([math.nan] * len(part), index=part.index)
    mean = pd.to_numeric(part.get("fdr_mean_s", nan), errors="coerce")
    low = pd.to_numeric(part.get("fdr_ci_low_s", nan), errors="coerce")
    high = pd.to_numeric(part.get("fdr_ci_high_s", nan), errors="coerce")

    def length(values: pd.Series) -> pd.Series:
        finite = values.where(np.isfinite(values.to_numpy(dtype=float)))
        return finite.fillna(0.0).clip(lower=0.0)

    return mean.fillna(0.0), [length(mean - low), length(high - mean)]


def figure(summary: pd.DataFrame, path: Path, title: str) -> None:
    fig, (left, right) = plt.subplots(1, 2, figsize=(12.5, 4.2), dpi=150)
    part = summary.sort_values(["task", "framework"])
    labels = [
        f"{row_label(r).replace('_constraint', '')}\n{r['task'].split('_')[0]}"
        for _, r in part.iterrows()
    ]
    x = range(len(part))
    low = (part["success_rate"] - part["success_low"]).clip(lower=0)
    high = (part["success_high"] - part["success_rate"]).clip(lower=0)
    left.bar(x, part["success_rate"], yerr=[low, high], capsize=2, color="#4c72b0")
    left.set_ylim(0, 1.05)
    left.set_ylabel("task success rate (Wilson 95 % CI)")
    left.set_xticks(list(x), labels, fontsize=7)
    fdr, fdr_err = fdr_bars(part)
    right.bar(x, fdr, yerr=fdr_err, capsize=2, color="#c44e52")
    right.set_ylabel("mean FDR time (s, simulation; 95 % CI)")
    right.set_xticks(list(x), labels, fontsize=7)
    for ax in (left, right):
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


KEYFRAMES = ("fault", "verdict", "stop", "recovery_motion", "recovered", "collision")
"""Keyframe suffixes of the media files (``<stem>_<event>.png``) in causal order, the order
used where the saved tables give no time for an event."""


def keyframe_times(episode: pd.Series, stages: pd.DataFrame | None) -> dict[str, float]:
    """Seconds since the fault of each keyframe event of one episode, as far as the saved
    tables give them: the episode row has the verdict, the stop's arrival and the end of the
    recovery (FDR time) and the first robot-human contact, the stage table the start of the
    first recovery motion."""

    def number(value: object) -> float | None:
        x = pd.to_numeric(pd.Series([value]), errors="coerce").iloc[0]
        return float(x) if pd.notna(x) and math.isfinite(x) else None

    times = {
        "fault": 0.0,
        "verdict": number(episode.get("detection_s")),
        "stop": number(episode.get("stop_s")),
        "recovered": number(episode.get("fdr_s")),
        "collision": number(episode.get("collision_s")),  # absent in runs before it was saved
    }
    if stages is not None and {"stage", "start_s", "fault_s"} <= set(stages.columns):
        mine = stages[
            (stages["point"] == episode["point"])
            & (stages["replication"] == episode["replication"])
            & (stages["stage"] == "execution")
        ]
        if len(mine):
            times["recovery_motion"] = number(
                float(mine["start_s"].min()) - float(mine["fault_s"].iloc[0])
            )
    return {k: v for k, v in times.items() if v is not None}


def keyframe_order(suffixes: list[str], times: dict[str, float]) -> list[str]:
    """The keyframe suffixes in the episode's event order: by time where the times are
    known; an event without one keeps its causal place, right after the event before it."""
    rank_of = {k: i for i, k in enumerate(KEYFRAMES)}
    causal = sorted(suffixes, key=lambda k: rank_of.get(k, len(KEYFRAMES)))
    keys = []
    previous = -math.inf
    for rank, suffix in enumerate(causal):
        t = times.get(suffix)
        previous = previous if t is None else t  # an unknown time: the last known one
        keys.append((previous, rank))  # ties keep the causal order
    return [suffix for _, suffix in sorted(zip(keys, causal, strict=True))]


def ordered_media(
    paths: list[Path], episodes: pd.DataFrame, stages: pd.DataFrame | None = None
) -> list[Path]:
    """Media files per rendered episode (episodes by name), each episode's animation first
    and then its keyframes in event time order, not alphabetically."""
    rows: dict[str, pd.Series] = {}
    if {"framework", "task", "fault_kind"} <= set(episodes.columns):
        rendered = episodes
        if "rendered" in episodes:
            rendered = episodes[episodes["rendered"].astype(str).str.lower().isin(["true", "1"])]
        for _, row in rendered.iterrows():
            rows.setdefault(f"{row['framework']}_{row['task']}_{row['fault_kind']}", row)
    by_stem: dict[str, dict[str, Path]] = {}
    others: list[Path] = []
    for path in paths:
        suffix = next((k for k in KEYFRAMES if path.stem.endswith(f"_{k}")), None)
        if path.suffix == ".png" and suffix is not None:
            by_stem.setdefault(path.stem[: -len(suffix) - 1], {})[suffix] = path
        elif path.suffix == ".gif":
            by_stem.setdefault(path.stem, {})[""] = path
        else:
            others.append(path)
    ordered: list[Path] = []
    for stem in sorted(by_stem):
        frames = by_stem[stem]
        if "" in frames:
            ordered.append(frames.pop(""))
        row = rows.get(stem)
        times = keyframe_times(row, stages) if row is not None else {}
        ordered += [frames[k] for k in keyframe_order(list(frames), times)]
    return ordered + sorted(others)


def twin_comparison_line(episodes: pd.DataFrame) -> str:
    """How often the contours twin's verdict differed from the boxes twin's (over the
    contours episodes, where a sweep also ran the boxes)."""
    swept = episodes.get("cosim.twin.geometry")
    if swept is not None:
        episodes = episodes[swept == "contours"]
    checks = int(episodes["twin_verifications"].fillna(0).sum())
    differ = int(episodes["twin_disagreements"].fillna(0).sum())
    missing = int(episodes["twin_missing_bodies"].fillna(0).sum())
    share = f" ({100.0 * differ / checks:.1f} %)" if checks else ""
    return (
        f"The twin was built from contours (`cosim.twin.geometry: contours`): edge points "
        f"back-projected from the rgbd camera's depth, B-spline outlines extruded over their "
        f"height. Every verification was also made on the exact boxes: {differ} of {checks} "
        f"verifications{share} disagree, in "
        f"{int((episodes['twin_disagreements'].fillna(0) > 0).sum())} of {len(episodes)} "
        f"episodes; bodies the camera did not see (left out of the contours twin): "
        f"{missing} over all verifications.\n"
    )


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
    media = (
        ordered_media(
            list(media_dir.glob("*")),
            episodes,
            runs.table(files.COSIM_STAGES_CSV) if runs.exists(files.COSIM_STAGES_CSV) else None,
        )
        if media_dir.is_dir()
        else []
    )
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
    variants = variant_gap_markdown(summary)  # "" unless a baseline input was swept
    sections += _success_sections(runs, summary, manifest, swept=bool(variants))
    sections += _variant_sections(variants)
    sections += _false_alarm_sections(episodes)
    sections += _paired_sections(episodes)
    sections += _reconciliation_sections(runs)
    if "twin_disagreements" in episodes.columns:
        sections += ["## Digital twin from contours\n", twin_comparison_line(episodes)]
    sections += _capacity_sections(runs, episodes)
    sections += _failure_sections(episodes) + _media_sections(media)
    sections.append(
        "Wall-clock figures (the real-time factor of the co-simulation) are measurements of "
        "the machine, not results: `gocfdr bench` prints them (reports/BENCHMARKS.md).\n"
    )
    sections.append(environment_section(manifest))
    runs.write_text(files.REPORT_MD, "\n".join(s for s in sections if s))  # "" = no section
    return runs.path(files.REPORT_MD)


def _capacity_sections(runs: store.RunStore, episodes: pd.DataFrame) -> list:
    """A factory run (one row per cell): the capacity table, line and figure, per cell."""
    if "cell" not in episodes.columns:
        return []
    from gocfdr_des.studies.cosim.capacity import (
        capacity_figure,
        capacity_line,
        capacity_markdown,
        capacity_table,
        cell_markdown,
    )

    table = capacity_table(episodes)
    line = capacity_line(table)
    runs.write_table(files.CAPACITY_CSV, table)
    runs.write_table(files.CAPACITY_LINE_CSV, line)
    capacity_figure(table, line, runs.path(files.CAPACITY_PNG))
    return [
        "## Factory capacity\n",
        capacity_markdown(table, line),
        f"![capacity]({files.CAPACITY_PNG})\n",
        cell_markdown(episodes),
    ]


def _success_sections(
    runs: store.RunStore, summary: pd.DataFrame, manifest: dict, *, swept: bool = False
) -> list:
    """GoC's success rate against the baselines' beside the paper's statements."""
    claims = (
        runs.json(files.REFERENCE_JSON).get("success_claims", [])
        if runs.exists(files.REFERENCE_JSON)
        else []
    )
    scenario = runs.json(files.SCENARIO_JSON) if runs.exists(files.SCENARIO_JSON) else {}
    information = (scenario.get("cosim") or {}).get("recovery_information", "full_state")
    if swept:  # a baseline input swept: its own section compares
        return []
    comparison = success_comparison(summary, claims, information)
    if not comparison:
        return []
    return [
        "## Success rate against the paper's statements\n",
        "Difference of GoC's success rate from the baseline's, in percentage "
        "points, per task; the paper column quotes Sec. V-B/V-C. Task-level recovery "
        f"planners run with `cosim.recovery_information: {information}` "
        "(`cosim/planners/observations.py`: under `representation` each framework's "
        "planner rebuilds the scene from its own observation only).\n",
        paper_warning(manifest),
        comparison,
    ]


def _variant_sections(table: str) -> list:
    """GoC against each labelled baseline variant ([] without one)."""
    if not table:
        return []
    return [
        "## GoC against each baseline variant\n",
        "Each variant is one setting of a baseline input (its label); GoC's row of the same "
        "task, on the same episodes (replication r: the same scene, fault and fault time), "
        "is the reference. Gap: GoC's success rate minus the variant's, in percentage "
        "points (`studies/cosim/variant_gaps.py`).\n",
        table,
    ]


def _false_alarm_sections(episodes: pd.DataFrame) -> list:
    """The false alarms per point ([] without one)."""
    table = false_alarm_markdown(episodes)
    if not table:
        return []
    return [
        "## False alarms\n",
        "A false alarm is a check whose scene graph shows a fault the physics does not have "
        "(perception errors; with the exact graph, a physics event no injected fault caused). "
        "Under `cosim.false_alarms: act` each one raised while no attempt is open stops the "
        "robot, asks the recovery model (its first round at the edge) and resumes the "
        "interrupted step; the halt runs from the stop's arrival to the resume's "
        "(`cosim/false_alarm_response.py`).\n",
        table,
    ]


def _paired_sections(episodes: pd.DataFrame) -> list:
    """The recovery model against the teacher on the same episodes ([] without a pairing)."""
    table = paired_outcomes(episodes)
    if table.empty:
        return []
    return [
        "## The recovery model against the teacher, episode by episode\n",
        "The points that differ only in `cosim.recovery_model` ran the same replications: "
        "replication r starts from the same scene, fault and fault time under the model "
        "and under the teacher (the symbolic replanner on the physics state), so their "
        "outcomes are paired. McNemar p: the exact two-sided test of the discordant pairs "
        "(`results/paired.py`). An invalid answer (one the twin's check rejects) "
        "executes nothing, so the fault stays and re-opens, unless `fdr.goc.teacher` names "
        "a teacher to take over.\n",
        paired_markdown(table),
    ]


def _reconciliation_sections(runs: store.RunStore) -> list:
    """The FDR DES against the co-simulation, category by category ([] without the table)."""
    if not runs.exists(files.RECONCILIATION_CSV):
        return []
    return [
        "## FDR DES against the co-simulation, category by category\n",
        "The FDR DES runs every point of this scenario with the same configuration "
        "(channel, devices, serving, framework settings, replications); both FDR times "
        "are split by one rule (`vocabulary.fdr_category`: service up to the verdict is "
        "detection, waiting for a device queueing, then transmission, inference, twin, "
        "execution; `other` is what no category covers). The DES's recovery-motion "
        "durations are the ones the committed co-simulation reports measured "
        "(`fdr.recovery_motions`). Difference = co-simulation minus DES; each cause is "
        "the rule of `studies/cosim/reconcile.py` for the category, level and framework, "
        f"with this run's figures. Per task and fault type: `{files.RECONCILIATION_CSV}`.\n",
        reconciliation_markdown(runs.table(files.RECONCILIATION_CSV)),
    ]


def _failure_sections(episodes: pd.DataFrame) -> list:
    """Why episodes failed, by reason ([] when none did)."""
    failures = episodes[~episodes["success"].astype(bool)]
    if not len(failures):
        return []
    reasons = failures["reasons"].fillna("").str.split("; ").explode().value_counts()
    return [
        "## Why episodes failed\n",
        "\n".join(f"- {count} x {reason}" for reason, count in reasons.items() if reason) + "\n",
    ]


def _media_sections(media: list[Path]) -> list:
    """The rendered keyframes and animations of replication 0 ([] without media)."""
    if not media:
        return []
    lines = []
    for path in media:
        rel = f"{files.MEDIA_DIR}/{path.name}"
        lines.append(
            f"![{path.stem}]({rel})"
            if path.suffix == ".png"
            else f"- animation: [{path.name}]({rel})"
        )
    # one block, ended by a blank line (a bare "" section would be dropped below)
    return ["## Rendered episodes (replication 0)\n", "\n".join(lines) + "\n"]
