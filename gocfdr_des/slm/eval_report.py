"""The held-out evaluation's report: rates with Wilson intervals, the paper's figures beside
them, and the paper's comparisons tested (:mod:`.comparisons`)."""

from __future__ import annotations

from typing import Any

from gocfdr_des.vocabulary import PROPOSED_FRAMEWORK

PAPER_SUCCESS = {
    "LoRA fine-tuned, no distillation": 0.72,
    "LoRA fine-tuned and distilled": 0.92,
    "teacher LLM": 0.92,
}
"""The paper's Sec. V-D task-level success rates (typed from the paper), for the comparison
line only. The paper's 72 % is the fine-tuned SLM before distillation; the vanilla SLM is
left out of its figure because it always failed."""


def wilson_interval(successes: int, n: int) -> tuple[float, float]:
    """The 95 % Wilson score interval of ``successes`` of ``n`` (Wilson 1927) as (low, high),
    from :func:`gocfdr_des.results.statistics.wilson_interval`; (0, 1) for no trial."""
    from gocfdr_des.results.statistics import wilson_interval as proportion

    if n == 0:
        return (0.0, 1.0)
    interval = proportion(successes, n)
    return (interval.low, interval.high)


def count_cell(entry: dict[str, Any], n: int) -> str:
    """``k/n rate % [lo, hi]`` of one count."""
    lo, hi = entry["wilson95"]
    return f"{entry['k']}/{n} {100 * entry['rate']:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"


def report_text(summary: dict[str, Any]) -> str:
    res = summary["results"]
    kind = summary.get("config", {}).get("framework", PROPOSED_FRAMEWORK)
    rows = "GoC" if kind == PROPOSED_FRAMEWORK else f"`{kind}`"
    lines = [
        f"# SLM recovery evaluation ({summary['prompts']} held-out {rows} task-level prompts, "
        f"split `{summary.get('split', 'test')}`)",
        "",
        "Rates with 95 % Wilson intervals. Validity: parses / schema-valid / passes the twin's "
        "check; agreement: the teacher's exact action list; success: the command executed in the "
        "co-simulation as the episode's one recovery attempt.",
        "",
        "| variant | parses | schema-valid | twin-valid | agrees with teacher | success "
        "| tokens/s |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    names = ("parses", "schema_valid", "twin_ok", "agree", "success")
    for variant, r in res.items():
        cells = [count_cell(r[c], r["n"]) for c in names]
        tps = f"{r['tokens_per_s']:.1f}" if r["tokens_per_s"] else "-"
        lines.append(f"| {variant} | " + " | ".join(cells) + f" | {tps} |")
    paper = ", ".join(f"{k} {100 * v:.0f} %" for k, v in PAPER_SUCCESS.items())
    lines += ["", f"Paper (Sec. V-D) task-level success: {paper}.", ""]
    lines += [f"Engine: {summary.get('config', {}).get('engine', 'transformers')}."]
    equal = summary.get("equal_to_reference") or {}
    if equal:
        lines[-1] += (
            " Answers equal to the adapter folder's reference answers: "
            + ", ".join(f"{variant} {same}/{n}" for variant, (same, n) in equal.items())
            + "."
        )
    lines.append("")
    lines += comparison_lines(summary.get("comparisons") or [])
    return "\n".join(lines) + "\n"


CLAIM_WORDS = {
    "less": "below",
    "greater": "above",
    "non-inferior": "not worse by more than the margin than",
}


def _non_inferior_cell(c: dict[str, Any]) -> str:
    """The verdict at the margin, for the comparisons that claim non-inferiority only."""
    if c["claim"] != "non-inferior":
        return "-"
    return "yes" if c["non_inferior"] else "no"


def comparison_lines(comparisons: list[dict[str, Any]]) -> list[str]:
    """The paper's comparisons (:mod:`.comparisons`) as a table."""
    if not comparisons:
        return []
    margin = 100 * comparisons[0]["margin"]
    lines = [
        f"Comparisons of success the paper makes (Fisher's exact test; difference with "
        f"Newcombe's 95 % interval; non-inferiority margin {margin:.0f} points, fixed in "
        "advance):",
        "",
        "| challenger | reference | the paper's claim | difference (points) | Fisher p, one-sided "
        "| Fisher p, two-sided | non-inferior |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in comparisons:
        lo, hi = c["newcombe95"]
        lines.append(
            f"| {c['challenger']} ({c['k'][0]}/{c['n'][0]}) | {c['reference']} ({c['k'][1]}/"
            f"{c['n'][1]}) | {CLAIM_WORDS[c['claim']]} | {100 * c['difference']:+.1f} "
            f"[{100 * lo:+.1f}, {100 * hi:+.1f}] | {c['fisher_p_one_sided']:.3g} | "
            f"{c['fisher_p_two_sided']:.3g} | {_non_inferior_cell(c)} |"
        )
    return lines
