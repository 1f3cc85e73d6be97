"""From the evaluations to the tables: tornado swings, Morris / Sobol indices, the input
values that would reproduce each paper figure.

* **tornado** (one at a time): per output and input, the output at the input's low and
  high with the others at nominal, and the swing ``|high - low|``; inputs ranked by swing.
* **global**: SALib's Morris analysis (``mu*``, its bootstrap CI, ``sigma``; elementary
  effects in unit-range coordinates, so ``mu*`` is in output units per unit of normalised
  input) or Sobol' (``S1``, ``ST`` with CIs) on the global design.
* **reproducing the paper**: per output and input, the input value where the piecewise
  linear interpolation through (low, nominal, high) meets the paper's figure, if it does
  within the range; the top-ranked such input is re-simulated ("verify") where the block
  asks for it. The sensitivity range of an output is the span over every evaluation.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
import pandas as pd

from gocfdr_des.studies.sensitivity.design import InputRange, problem


def wide(rows: pd.DataFrame) -> pd.DataFrame:
    """One row per evaluation: phase, label, input values and one column per output."""
    index = ["evaluation", "phase", "label", *[c for c in rows if c.startswith("input:")]]
    table = rows.pivot_table(index=index, columns="output", values="value", aggfunc="first")
    return table.reset_index().sort_values("evaluation").reset_index(drop=True)


def crossing(xs: list[float], ys: list[float], target: float) -> float | None:
    """The x where the piecewise-linear curve through sorted (xs, ys) first meets target."""
    points = list(zip(xs, ys, strict=True))
    for (x0, y0), (x1, y1) in itertools.pairwise(points):
        if any(map(math.isnan, (y0, y1))):
            continue
        if y0 == target:
            return x0
        if (y0 - target) * (y1 - target) < 0 or y1 == target:
            return x0 + (target - y0) * (x1 - x0) / (y1 - y0)
    return None


def sensitivity_table(
    evaluations: pd.DataFrame,
    ranges: list[InputRange],
    paper: dict[str, float | None],
    method: str,
    unit_design: np.ndarray,
    seed: int,
    levels: int,
) -> pd.DataFrame:
    """``sensitivity.csv``: per output x input, the tornado and global indices."""
    outputs = [c for c in evaluations if not c.startswith("input:") and c not in _META]
    nominal = evaluations[evaluations["phase"] == "nominal"].iloc[0]
    design_rows = evaluations[evaluations["phase"] == method]
    rows: list[dict[str, Any]] = []
    for output in outputs:
        indices = _global_indices(method, ranges, unit_design, design_rows[output], seed, levels)
        for k, r in enumerate(ranges):
            low = _at(evaluations, f"{r.key}=low", output)
            high = _at(evaluations, f"{r.key}=high", output)
            target = paper.get(output)
            xs, ys = [r.low, r.nominal, r.high], [low, float(nominal[output]), high]
            reach = None
            if target is not None:
                reach = crossing(xs, ys, target) if r.low < r.nominal < r.high else None
                if reach is None and not r.low < r.nominal < r.high:
                    reach = crossing([r.low, r.high], [low, high], target)
            rows.append(
                {
                    "output": output,
                    "input": r.key,
                    "input_nominal": r.nominal,
                    "input_low": r.low,
                    "input_high": r.high,
                    "distribution": r.distribution,
                    "output_nominal": float(nominal[output]),
                    "output_at_low": low,
                    "output_at_high": high,
                    "swing": abs(high - low),
                    "paper": target,
                    "input_reproducing_paper": reach,
                    "method": method,
                    **{name: values[k] for name, values in indices.items()},
                }
            )
    table = pd.DataFrame(rows)
    table["rank"] = (
        table.groupby("output")["swing"].rank(ascending=False, method="first").astype(int)
    )
    return table.sort_values(["output", "rank"], kind="stable").reset_index(drop=True)


_META = {"evaluation", "phase", "label"}


def _at(evaluations: pd.DataFrame, label: str, output: str) -> float:
    row = evaluations[evaluations["label"] == label]
    return float(row.iloc[0][output]) if len(row) else float("nan")


def _global_indices(
    method: str,
    ranges: list[InputRange],
    unit: np.ndarray,
    y: pd.Series,
    seed: int,
    levels: int,
) -> dict[str, list[float]]:
    values = y.to_numpy(float)
    k = len(ranges)
    nan = [float("nan")] * k
    if len(values) == 0 or not np.all(np.isfinite(values)):
        keys = ("mu_star", "mu_star_conf", "sigma") if method == "morris" else _SOBOL
        return {key: nan for key in keys}
    if float(np.ptp(values)) == 0.0:  # no input moves it: every index is zero
        keys = ("mu_star", "mu_star_conf", "sigma") if method == "morris" else _SOBOL
        return {key: [0.0] * k for key in keys}
    if method == "morris":
        from SALib.analyze import morris

        res = morris.analyze(
            problem(ranges), unit, values, num_levels=levels, seed=seed, num_resamples=200
        )
        return {
            "mu_star": list(map(float, res["mu_star"])),
            "mu_star_conf": list(map(float, res["mu_star_conf"])),
            "sigma": list(map(float, res["sigma"])),
        }
    from SALib.analyze import sobol

    res = sobol.analyze(problem(ranges), values, calc_second_order=False, seed=seed)
    return {key: list(map(float, res[key])) for key in _SOBOL}


_SOBOL = ("S1", "S1_conf", "ST", "ST_conf")


def output_summary(
    evaluations: pd.DataFrame, table: pd.DataFrame, paper: dict[str, float | None]
) -> pd.DataFrame:
    """Per output: nominal, the span over every evaluation, the most influential inputs and
    the value (if any) of the top-ranked input that reproduces the paper's figure."""
    rows = []
    for output, group in table.groupby("output", sort=False):
        values = evaluations.loc[evaluations["phase"] != "verify", output].astype(float)
        group = group.sort_values("rank")
        target = paper.get(output)
        reach = group.dropna(subset=["input_reproducing_paper"])
        closest = None
        if target is not None and values.notna().any():
            i = (values - target).abs().idxmin()
            closest = (float(values[i]), int(evaluations.loc[i, "evaluation"]))
        rows.append(
            {
                "output": output,
                "paper": target,
                "output_nominal": float(group.iloc[0]["output_nominal"]),
                "range_low": float(values.min()),
                "range_high": float(values.max()),
                "top_inputs": "; ".join(group[group["swing"] > 0]["input"].head(3)),
                "top_swing": float(group.iloc[0]["swing"]),
                "reproducing_input": reach.iloc[0]["input"] if len(reach) else "",
                "reproducing_value": float(reach.iloc[0]["input_reproducing_paper"])
                if len(reach)
                else None,
                "closest_evaluated": closest[0] if closest else None,
                "closest_evaluation": closest[1] if closest else None,
            }
        )
    return pd.DataFrame(rows)
