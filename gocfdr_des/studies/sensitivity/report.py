"""The report of a sensitivity run, rebuilt from its saved files only: the inputs, the
headline table (range, most influential inputs, what would reproduce the paper) and, per
output, its tornado plot and a short account."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from gocfdr_des.results import files
from gocfdr_des.results.provenance import environment_section
from gocfdr_des.results.store import RunStore

TORNADO_INPUTS = 12  # bars per tornado plot (the largest swings)


def _num(value: object, digits: int = 4) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    return f"{float(value):.{digits}g}"


def tornado_plot(table: pd.DataFrame, output: str, path: Path) -> None:
    """Output at each input's low (blue) and high (orange), others at nominal."""
    rows = table[table["output"] == output].sort_values("rank").head(TORNADO_INPUTS)[::-1]
    nominal = float(rows["output_nominal"].iloc[0])
    height = 0.3 * len(rows) + 1.2
    fig, ax = plt.subplots(figsize=(8.0, height))
    fig.subplots_adjust(left=0.42, right=0.97, bottom=0.7 / height, top=1 - 0.15 / height)
    y = range(len(rows))
    ax.barh(y, rows["output_at_low"] - nominal, left=nominal, color="#4c72b0", label="input low")
    ax.barh(
        y,
        rows["output_at_high"] - nominal,
        left=nominal,
        color="#dd8452",
        alpha=0.8,
        label="input high",
    )
    ax.axvline(nominal, color="black", lw=1, label="nominal")
    paper = rows["paper"].iloc[0]
    if paper is not None and not pd.isna(paper):
        ax.axvline(float(paper), color="crimson", ls="--", lw=1, label="paper")
    ax.set_yticks(list(y), [str(k) for k in rows["input"]], fontsize=7)
    ax.set_xlabel(output if len(output) < 70 else output[:67] + "...", fontsize=8)
    ax.legend(fontsize=7, loc="best")
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _global_text(row: pd.Series) -> str:
    if row.get("method") == "sobol":
        return (
            f"S1 {_num(row.get('S1'), 2)} +- {_num(row.get('S1_conf'), 2)}, "
            f"ST {_num(row.get('ST'), 2)} +- {_num(row.get('ST_conf'), 2)}"
        )
    return (
        f"mu* {_num(row.get('mu_star'), 3)} +- {_num(row.get('mu_star_conf'), 2)}, "
        f"sigma {_num(row.get('sigma'), 3)}"
    )


def _ranking_lines(rows: pd.DataFrame) -> list[str]:
    """Whether the global design ranks the two most influential inputs apart: their 95 %
    intervals (Morris mu*, Sobol' ST; SALib's bootstrap) overlap or not."""
    sobol = (rows.get("method") == "sobol").any() if "method" in rows.columns else False
    value, conf = ("ST", "ST_conf") if sobol else ("mu_star", "mu_star_conf")
    if value not in rows.columns or conf not in rows.columns:
        return []
    ranked = rows.dropna(subset=[value, conf]).sort_values(value, ascending=False)
    if len(ranked) < 2 or not float(ranked[value].iloc[0]) > 0:
        return []
    (first, second) = (ranked.iloc[0], ranked.iloc[1])
    low_first = float(first[value]) - float(first[conf])
    high_second = float(second[value]) + float(second[conf])
    name = "mu*" if not sobol else "ST"
    spans = (
        f"`{first['input']}` {name} {_num(first[value], 3)} +- {_num(first[conf], 2)}, "
        f"`{second['input']}` {_num(second[value], 3)} +- {_num(second[conf], 2)}"
    )
    if low_first > high_second:
        return [f"- The global design ranks the first apart from the second ({spans})."]
    return [
        f"- The global design does not rank the first two apart: their 95 % intervals "
        f"overlap ({spans}); a larger design would be needed to order them."
    ]


def _inputs(top: object) -> str:
    if not isinstance(top, str) or not top:
        return "none (no input moves it)"
    return ", ".join(f"`{x}`" for x in top.split("; "))


def write_sensitivity_report(out_dir: str | Path) -> Path:
    out = Path(out_dir)
    runs = RunStore(out)
    table = runs.table(files.SENSITIVITY_CSV)
    summary = runs.table(files.SENSITIVITY_OUTPUTS_CSV)
    inputs = runs.table(files.SENSITIVITY_INPUTS_CSV)
    meta = runs.json(files.SENSITIVITY_JSON)
    spec = runs.json(files.SCENARIO_JSON)
    lines = _intro_lines(spec, meta)
    lines += _input_lines(inputs)
    lines += _headline_lines(summary)
    lines += _per_output_lines(summary, table, out)
    if runs.exists(files.MANIFEST_JSON):
        lines += ["", environment_section(runs.json(files.MANIFEST_JSON))]
    path = out / files.REPORT_MD
    runs.write_text(files.REPORT_MD, "\n".join(lines).rstrip() + "\n")
    return path


def _intro_lines(spec: dict, meta: dict) -> list[str]:
    """The title, the design and the inputs table's head."""
    method = meta["method"]
    design = (
        f"Morris, {meta['morris']['trajectories']} trajectories on {meta['morris']['levels']} "
        "levels"
        if method == "morris"
        else f"Sobol' (Saltelli), N = {meta['sobol']['samples']}"
    )
    lines = [
        f"# Sensitivity analysis: {spec['name']}",
        "",
        spec.get("description", "").strip(),
        "",
        f"One-at-a-time sweeps (tornado: each input at its low and high, the others at "
        f"nominal) and a global analysis ({design}; SALib), {meta['evaluations']} "
        f"evaluations plus {meta['verifications']} re-simulations of the values that "
        "reproduce a paper figure. "
        + (
            f"Each evaluation simulates the {meta['points_per_evaluation']} sweep points at "
            f"{meta['replications']} replications (the full run: {meta['full_replications']}"
            "), every evaluation with the same random streams (common random numbers), so "
            "differences between evaluations are the inputs' effect, not noise; the nominal "
            "here is therefore close to, not equal to, the full run's value. A probability "
            "input acts through a few uniform draws per evaluation, so its output is a step "
            "function of it: a zero swing means no draw fell in its range, and a value "
            "interpolated to reproduce the paper may re-simulate to the nominal."
            if meta["points_per_evaluation"]
            else "Outputs are the closed forms of Sec. IV-C (no simulation, no noise)."
        ),
        'Design seeded from the named stream `("sensitivity", method)` of the scenario seed.',
        "",
        "## Inputs",
        "",
        "| input | nominal | low | high | distribution | note |",
        "|---|---|---|---|---|---|",
    ]
    return lines


def _input_lines(inputs: pd.DataFrame) -> list[str]:
    """One row per uncertain input."""
    lines = []
    for _, r in inputs.iterrows():
        note = r["note"] if isinstance(r["note"], str) else ""
        lines.append(
            f"| `{r['input']}` | {_num(r['nominal'])} | {_num(r['low'])} | {_num(r['high'])} | "
            f"{r['distribution']}{' (integer)' if r['integer'] else ''} | {note} |"
        )
    return lines


def _headline_lines(summary: pd.DataFrame) -> list[str]:
    """The headline outputs against the paper."""
    lines: list[str] = []
    lines += [
        "",
        "## Headline outputs",
        "",
        "Range: the span of the output over every evaluation (tornado and global design). "
        "Reproduces the paper: the most influential single input whose range contains the "
        "paper's figure (piecewise-linear through its low, nominal and high outputs), at the "
        "value given, with the output re-simulated there.",
        "",
        "| output | paper | nominal | range | most influential inputs (largest swing first) | "
        "reproduces the paper at | re-simulated |",
        "|---|---|---|---|---|---|---|",
    ]
    for _, s in summary.iterrows():
        reach = (
            f"`{s['reproducing_input']}` = {_num(s['reproducing_value'])}"
            if isinstance(s["reproducing_input"], str) and s["reproducing_input"]
            else "no single input in its range"
        )
        lines.append(
            f"| {s['output']} | {_num(s['paper'])} | {_num(s['output_nominal'])} | "
            f"[{_num(s['range_low'])}, {_num(s['range_high'])}] | "
            f"{_inputs(s['top_inputs'])} | {reach} | "
            f"{_num(s['verified_output'])} |"
        )
    return lines


def _per_output_lines(summary: pd.DataFrame, table: pd.DataFrame, out: Path) -> list[str]:
    """Per output: its tornado plot, the three largest swings and how close the paper is."""
    lines: list[str] = []
    lines += ["", "## Per output", ""]
    for i, s in summary.iterrows():
        name = files.tornado_png(i + 1)
        rows = table[table["output"] == s["output"]].sort_values("rank")
        lines += [f"### {s['output']}", ""]
        if (rows["swing"] > 0).any():
            tornado_plot(table, s["output"], out / name)
            lines += [f"![tornado]({name})", ""]
        else:
            lines += ["No input moves this output within its range (no tornado plot).", ""]
        for _, r in rows[rows["swing"] > 0].head(3).iterrows():
            lines.append(
                f"- `{r['input']}` {_num(r['input_low'])} -> {_num(r['output_at_low'])}, "
                f"{_num(r['input_high'])} -> {_num(r['output_at_high'])} (swing "
                f"{_num(r['swing'], 3)}; {_global_text(r)})"
            )
        lines += _ranking_lines(rows)
        paper = s["paper"]
        if paper is None or pd.isna(paper):
            lines.append("- The paper gives a bound, not a value, here.")
        elif isinstance(s["reproducing_input"], str) and s["reproducing_input"]:
            lines.append(
                f"- The paper's {_num(paper)} is reached by `{s['reproducing_input']}` = "
                f"{_num(s['reproducing_value'])} with the other inputs at nominal "
                f"(re-simulated: {_num(s['verified_output'])})."
            )
        else:
            lines.append(
                f"- No single input reaches the paper's {_num(paper)} within its range; the "
                f"closest evaluated combination gives {_num(s['closest_evaluated'])} "
                f"(evaluation {_num(s['closest_evaluation'])} in "
                f"`{files.SENSITIVITY_EVALUATIONS_CSV}`)."
            )
        lines.append("")
    return lines
