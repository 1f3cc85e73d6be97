"""Tables from saved results: the Table II layout (Markdown and booktabs LaTeX) and the
comparison against published values."""

from __future__ import annotations

import math

import pandas as pd

from gocfdr_des.vocabulary import (
    END_TO_END_STAGE,
    FRAME_WAIT_STAGE,
    QUEUEING_STAGE,
    SCHEME_LABELS,
    STAGE_LABELS,
)

TRANSMISSION_LABELS = {
    "scene_graph": "3D-SG Transmission",
    "edge_points": "Edge Point Transmission",
    "rgbd": "RGB-D Image Transmission",
    "point_cloud": "Point Cloud Transmission",
}


def format_hz(value_hz: float | None) -> str:
    if value_hz is None or (isinstance(value_hz, float) and not math.isfinite(value_hz)):
        return "none"
    for scale, unit in ((1e9, "GHz"), (1e6, "MHz"), (1e3, "kHz")):
        if abs(value_hz) >= scale:
            return f"{value_hz / scale:.4g} {unit}"
    return f"{value_hz:.4g} Hz"


def _cell(value: float | None) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "N/A"
    return f"{value:.2f}"


def table2_blocks(breakdown: pd.DataFrame) -> list[tuple[float, list[str], list[list[str]]]]:
    """One block per sweep point: (bandwidth_hz, header, rows) in Table II's layout."""
    wanted_reps = [r for r in TRANSMISSION_LABELS if (breakdown["representation"] == r).any()]
    extra = [
        s
        for s in (FRAME_WAIT_STAGE, QUEUEING_STAGE)
        if (breakdown.loc[breakdown["stage"] == s, "latency_ms"].abs() > 1e-12).any()
    ]
    header = (
        ["Scheme"]
        + [STAGE_LABELS[s] for s in STAGE_LABELS]
        + [TRANSMISSION_LABELS[r] for r in wanted_reps]
        + [s.replace("_", " ").capitalize() for s in extra]
        + ["End-to-End Delay"]
    )
    blocks = []
    for _point, frame in breakdown.groupby("point", sort=True):
        rows = []
        for scheme, rows_of_scheme in frame.groupby("scheme", sort=False):
            by_stage = rows_of_scheme.set_index("stage")["latency_ms"]
            uplink = rows_of_scheme[rows_of_scheme["stage"] == "uplink"]
            rep = uplink["representation"].iloc[0] if len(uplink) else None
            row = [SCHEME_LABELS.get(scheme, scheme)]
            row += [_cell(by_stage.get(s)) for s in STAGE_LABELS]
            row += [_cell(by_stage.get("uplink")) if r == rep else "N/A" for r in wanted_reps]
            row += [_cell(by_stage.get(s)) for s in extra]
            row.append(_cell(by_stage.get(END_TO_END_STAGE)))
            rows.append(row)
        blocks.append((float(frame["bandwidth_hz"].iloc[0]), header, rows))
    return blocks


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def breakdown_markdown(breakdown: pd.DataFrame) -> str:
    parts = ["End-to-end fault-detection latency breakdown (unit: ms), laid out as Table II."]
    for bandwidth_hz, header, rows in table2_blocks(breakdown):
        parts.append(f"\n**Bandwidth: {format_hz(bandwidth_hz)}**\n")
        parts.append(markdown_table(header, rows))
    return "\n".join(parts) + "\n"


def _tex_escape(text: str) -> str:
    return text.replace("&", r"\&").replace("%", r"\%").replace("_", r"\_")


def breakdown_latex(breakdown: pd.DataFrame) -> str:
    blocks = table2_blocks(breakdown)
    if not blocks:
        return ""
    header = blocks[0][1]
    ncol = len(header)
    lines = [
        "% requires \\usepackage{booktabs}",
        r"\begin{table*}[t]",
        r"\centering",
        r"\caption{End-to-end fault-detection latency breakdown (unit: ms).}",
        r"\begin{tabular}{l" + "r" * (ncol - 1) + "}",
        r"\toprule",
        " & ".join(_tex_escape(h) for h in header) + r" \\",
    ]
    for bandwidth_hz, _, rows in blocks:
        lines.append(r"\midrule")
        lines.append(
            rf"\multicolumn{{{ncol}}}{{c}}{{\textbf{{Bandwidth: {format_hz(bandwidth_hz)}}}}} \\"
        )
        lines.append(r"\midrule")
        lines += [" & ".join(_tex_escape(c) for c in row) + r" \\" for row in rows]
    lines += [r"\bottomrule", r"\end{tabular}", r"\end{table*}"]
    return "\n".join(lines) + "\n"


def comparison_frame(breakdown: pd.DataFrame, reference: dict, thresholds: dict) -> pd.DataFrame:
    """Model against published cells: ``model``, ``paper``, ``diff_pct``, and pass marks."""
    rows = []
    for cell in reference.get("cells", []):
        match = breakdown[
            (breakdown["scheme"] == cell["scheme"])
            & (breakdown["stage"] == cell["stage"])
            & ((breakdown["bandwidth_hz"] / cell["bandwidth_hz"] - 1).abs() < 1e-9)
        ]
        model = float(match["latency_ms"].iloc[0]) if len(match) else math.nan
        paper, bound = cell.get("latency_ms"), cell.get("below_ms")
        rows.append(
            {
                "quantity": f"{cell['stage']} latency",
                "bandwidth_hz": cell["bandwidth_hz"],
                "scheme": cell["scheme"],
                "unit": "ms",
                "model": model,
                "paper": paper if paper is not None else f"<{bound:g}",
                "diff_pct": (model / paper - 1) * 100 if paper else math.nan,
                "meets_bound": (model < bound) if bound is not None else None,
            }
        )
    for name in ("B1_hz", "B2_hz"):
        paper = reference.get("thresholds", {}).get(name)
        model = thresholds.get(name)
        if paper is None:
            continue
        rows.append(
            {
                "quantity": name.removesuffix("_hz"),
                "bandwidth_hz": math.nan,
                "scheme": "",
                "unit": "MHz",
                "model": (model or math.nan) / 1e6,
                "paper": paper / 1e6,
                "diff_pct": ((model or math.nan) / paper - 1) * 100,
                "meets_bound": None,
            }
        )
    return pd.DataFrame(rows)


def comparison_markdown(comparison: pd.DataFrame) -> str:
    header = ["Quantity", "Bandwidth", "Scheme", "Model", "Paper", "Difference"]
    rows = []
    for item in comparison.to_dict("records"):
        if item["meets_bound"] is not None and not (
            isinstance(item["meets_bound"], float) and math.isnan(item["meets_bound"])
        ):
            diff = "within bound" if item["meets_bound"] else "ABOVE bound"
        else:
            diff = f"{item['diff_pct']:+.2f} %"
        paper = item["paper"]
        paper_text = paper if isinstance(paper, str) else f"{paper:.4g} {item['unit']}"
        bandwidth = item["bandwidth_hz"]
        rows.append(
            [
                item["quantity"],
                ""
                if isinstance(bandwidth, float) and math.isnan(bandwidth)
                else format_hz(bandwidth),
                item["scheme"],
                f"{item['model']:.4g} {item['unit']}",
                paper_text,
                diff,
            ]
        )
    return markdown_table(header, rows)
