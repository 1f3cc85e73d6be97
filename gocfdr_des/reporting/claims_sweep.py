"""The sensitivity range of a success-gap claim from a co-simulation sweep of one baseline
input (``report.claims: sweep``), e.g. the textual baseline's description resolution in
``cosim_text_coarseness``.

Each labelled ``fdr.variant`` of the baseline is one setting of the input; for each, the
claim's gap is computed as the replay column computes it (GoC's success rate minus the
baseline's per task, in points; the smallest over tasks for "at least", the largest for
"up to"). The span over the settings is the claim's sensitivity range; the variant named
by ``report.claims_variant`` is the nominal setting.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pandas as pd

from gocfdr_des.vocabulary import PROPOSED_FRAMEWORK

__all__ = ["gap_span", "swept_inputs"]


def _gaps_by_variant(summary: pd.DataFrame, level: str, baseline: str) -> dict[str, list[float]]:
    at_level = summary[summary["level"] == level]
    goc = at_level[at_level["framework"] == PROPOSED_FRAMEWORK].drop_duplicates("task")
    rate = dict(zip(goc["task"], goc["success_rate"], strict=True))
    base = at_level[at_level["framework"] == baseline]
    if "variant" not in base.columns:
        return {}
    out: dict[str, list[float]] = {}
    for label, rows in base.groupby(base["variant"].astype("string").fillna(""), sort=False):
        if not label:
            continue
        pairs = zip(rows["task"], rows["success_rate"], strict=True)
        gaps = [100 * (rate[t] - r) for t, r in pairs if t in rate]
        if gaps:
            out[str(label)] = gaps
    return out


def gap_span(
    summary: pd.DataFrame,
    level: str,
    baseline: str,
    pick: Callable[[list[float]], float],
    *,
    paper: float,
    nominal: str | None,
    run: Path,
    inputs: str,
) -> dict[str, Any] | None:
    """The claim's sensitivity entry (the keys CLAIMS.md reads), None without variants."""
    by_variant = _gaps_by_variant(summary, level, baseline)
    values = {label: pick(gaps) for label, gaps in by_variant.items()}
    if not values:
        return None
    closest = min(values.values(), key=lambda v: abs(v - paper))
    return {
        "range_low": min(values.values()),
        "range_high": max(values.values()),
        "output_nominal": values.get(nominal or "", math.nan),
        "closest_evaluated": closest,
        "top_inputs": inputs,
        "run": run.name,
        "settings": "; ".join(f"{k} {v:+.0f}" for k, v in values.items()),
    }


def swept_inputs(raw: dict[str, Any]) -> str:
    """The dotted keys a sweep scenario varies besides its labels and frameworks."""
    sweep = raw.get("sweep") or {}
    keys = [*(sweep.get("grid") or {}), *(sweep.get("zip") or {})]
    return "; ".join(k for k in keys if k not in ("fdr.variant", "fdr.framework", "fdr.task"))
