"""From the tidy per-point rows to the tables of a run (pure pandas; no simulator imports).

Statistics conventions: a replication is the independent unit, so the confidence interval
of a mean is that of the pooled mean as a ratio estimator over replications (Student t,
``R - 1`` degrees of freedom; none from one replication); quantiles and the deadline-miss
probability pool every detected fault (order-statistic and Wilson intervals, which treat the
faults of one replication as independent).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from gocfdr_des.results.statistics import student_t_quantile, summarize

END_TO_END = "end_to_end"
KEY_COLUMNS = ["point", "scheme", "stage"]


def split_kinds(rows: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """``fault``, ``ue``, ``trace`` and ``frame`` rows, each with only its own columns."""
    out = {}
    for kind in ("fault", "ue", "trace", "frame", "window"):
        part = rows[rows["kind"] == kind] if len(rows) else rows
        out[kind] = part.dropna(axis=1, how="all").drop(columns="kind", errors="ignore")
        out[kind] = out[kind].reset_index(drop=True)
    return out


def _point_columns(points: pd.DataFrame) -> list[str]:
    return [c for c in points.columns if c != "point"]


def breakdown_table(faults: pd.DataFrame, ues: pd.DataFrame, points: pd.DataFrame) -> pd.DataFrame:
    """Mean latency per point, scheme and stage (the Table II view), with counts."""
    grouped = faults.groupby(KEY_COLUMNS, sort=False)
    table = grouped.agg(
        latency_ms=("latency_ms", "mean"),
        analytic_ms=("analytic_ms", "mean"),
        payload_bytes=("payload_bytes", "first"),
        representation=("representation", "first"),
        location=("location", "first"),
        replications=("replication", "nunique"),
        samples=("latency_ms", "size"),
    ).reset_index()
    counters = (
        ues.groupby(["point", "scheme"], sort=False)
        .agg(
            frames_captured=("frames_captured", "mean"),
            frames_dropped=("frames_dropped", "mean"),
            undetected=("undetected", "sum"),
        )
        .reset_index()
    )
    first = faults[(faults["replication"] == 0) & (faults["stage"] == END_TO_END)]
    first = first.groupby(["point", "scheme"], sort=False)["detecting_frame"].first().reset_index()
    table = table.merge(counters, on=["point", "scheme"], how="left")
    table = table.merge(first, on=["point", "scheme"], how="left")
    table = points.merge(table, on="point", how="right")
    order = [
        "point",
        *_point_columns(points),
        "scheme",
        "stage",
        "location",
        "representation",
        "latency_ms",
        "analytic_ms",
        "payload_bytes",
        "replications",
        "samples",
        "frames_captured",
        "frames_dropped",
        "undetected",
        "detecting_frame",
    ]
    return table[order]


def pooled_mean_ci(
    values: pd.Series, replications: pd.Series, confidence: float
) -> tuple[float, float, float]:
    """Mean over all samples with a CI that treats replications as the independent unit.

    The pooled mean is the ratio estimator ``sum_r S_r / sum_r N_r`` of per-replication sums
    ``S_r`` and counts ``N_r``; its variance is ``s_d^2 / (R Nbar^2)`` with
    ``d_r = S_r - mean N_r`` (the delta method), and the interval uses Student t with
    ``R - 1`` degrees of freedom. With one replication there is no interval (nan).
    """
    grouped = values.groupby(replications)
    return pooled_mean_ci_of(grouped.sum().to_numpy(), grouped.size().to_numpy(), confidence)


def pooled_mean_ci_of(
    sums: np.ndarray, counts: np.ndarray, confidence: float
) -> tuple[float, float, float]:
    """:func:`pooled_mean_ci` from the per-replication sums ``S_r`` and counts ``N_r``
    (replications in ascending order)."""
    mean = float(sums.sum() / counts.sum())
    reps = len(sums)
    if reps < 2:
        return mean, math.nan, math.nan
    residuals = sums - mean * counts
    variance = residuals.var(ddof=1) / (reps * counts.mean() ** 2)
    half = float(student_t_quantile(0.5 + confidence / 2, reps - 1) * math.sqrt(variance))
    return mean, mean - half, mean + half


def _replication_sums(faults: pd.DataFrame) -> dict[tuple, tuple[np.ndarray, np.ndarray]]:
    """Per (point, scheme, stage): the latency sums and counts of each replication, in
    ascending replication order, from one group-by over all faults. pandas sums each group
    in row order (compensated), as the per-group ``groupby(replication)`` of
    :func:`pooled_mean_ci` does, so the sums are the same to the bit."""
    grouped = faults.groupby([*KEY_COLUMNS, "replication"], sort=True)["latency_ms"]
    sums, sizes = grouped.sum(), grouped.size()
    index = sums.index
    keys = list(
        zip(*(index.get_level_values(i).tolist() for i in range(len(KEY_COLUMNS))), strict=True)
    )
    sum_values, size_values = sums.to_numpy(), sizes.to_numpy()
    out: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
    start = 0
    for end in range(1, len(keys) + 1):
        if end == len(keys) or keys[end] != keys[start]:
            out[keys[start]] = (sum_values[start:end], size_values[start:end])
            start = end
    return out


def summary_table(
    faults: pd.DataFrame,
    points: pd.DataFrame,
    *,
    deadline_s: float,
    quantiles: list[float],
    confidence: float,
) -> pd.DataFrame:
    """Per point, scheme and stage: mean (CI over replications), std, quantiles with CIs,
    deadline-miss probability (Wilson) and the replication count; latencies in ms."""
    rows = []
    pooled = _replication_sums(faults)
    for (point, scheme, stage), frame in faults.groupby(KEY_COLUMNS, sort=False):
        values_s = frame["latency_ms"].to_numpy() / 1e3
        stats = summarize(
            values_s, deadline_s=deadline_s, quantiles=quantiles, confidence=confidence
        )
        sums, counts = pooled[(point, scheme, stage)]
        _, low_ms, high_ms = pooled_mean_ci_of(sums, counts, confidence)
        stats["mean_ci_low"], stats["mean_ci_high"] = low_ms / 1e3, high_ms / 1e3
        row: dict[str, Any] = {
            "point": point,
            "scheme": scheme,
            "stage": stage,
            "replications": len(sums),  # the replications with a fault in this group
        }
        for key, value in stats.items():
            if key == "n":
                row["samples"] = value
            elif key.startswith("deadline_miss") or key == "deadline_s":
                row[key if key != "deadline_s" else "deadline_ms"] = (
                    value * 1e3 if key == "deadline_s" else value
                )
            else:
                row[f"{key}_ms"] = value * 1e3
        rows.append(row)
    table = pd.DataFrame(rows)
    return points.merge(table, on="point", how="right")


def per_ue_table(
    faults: pd.DataFrame, ues: pd.DataFrame, points: pd.DataFrame, deadline_s: float
) -> pd.DataFrame:
    """Per point, scheme and UE: end-to-end mean / p95 / deadline miss, and UE counters."""
    ends = faults[faults["stage"] == END_TO_END]
    latency = ends.groupby(["point", "scheme", "ue"], sort=False)["latency_ms"].agg(
        end_to_end_mean_ms="mean",
        end_to_end_p95_ms=lambda x: float(np.quantile(x, 0.95)),
        deadline_miss_p=lambda x: float(np.mean(x > deadline_s * 1e3)),
        detected_faults="size",
    )
    replications = ues.groupby(["point", "scheme", "ue"], sort=False)["replication"].nunique()
    counters = ues.groupby(["point", "scheme", "ue"], sort=False).agg(
        distance_m=("distance_m", "mean"),
        frames_captured=("frames_captured", "mean"),
        frames_dropped=("frames_dropped", "mean"),
        faults=("faults", "sum"),
        undetected=("undetected", "sum"),
        blocks_served=("blocks_served", "sum"),
        blocks_in_outage=("blocks_in_outage", "sum"),
    )
    table = counters.join(latency, how="left").join(replications.rename("replications"))
    table = table.reset_index()
    served = table["blocks_served"].where(table["blocks_served"] > 0)
    table["outage_fraction"] = table["blocks_in_outage"] / served
    return points.merge(table, on="point", how="right")


# -- thresholds under fading -------------------------------------------------------------
def _crossing_log(bandwidths: np.ndarray, local: np.ndarray, edge: np.ndarray) -> float:
    """First bandwidth where ``edge - local`` turns <= 0, by linear interpolation on log B."""
    diff = edge - local
    if np.all(diff > 0) or np.all(diff <= 0) or np.any(~np.isfinite(diff)):
        return math.nan
    for i in range(len(diff) - 1):
        if diff[i] > 0 >= diff[i + 1]:
            x0, x1 = math.log10(bandwidths[i]), math.log10(bandwidths[i + 1])
            frac = diff[i] / (diff[i] - diff[i + 1])
            return 10 ** (x0 + frac * (x1 - x0))
    return math.nan


def des_thresholds(
    faults: pd.DataFrame,
    bandwidth_of_point: dict[int, float],
    *,
    statistic: str,
    bootstrap: int,
    rng: np.random.Generator,
    confidence: float = 0.95,
) -> dict[str, Any]:
    """B1/B2 where the swept DES curves cross (``statistic`` = ``mean`` or ``p95``), with a
    bootstrap CI over replications (the same replications are resampled at every point)."""
    ends = faults[faults["stage"] == END_TO_END]
    points = sorted(bandwidth_of_point, key=bandwidth_of_point.get)
    bandwidths = np.array([bandwidth_of_point[p] for p in points])
    reps_at = {}  # per scheme: the replications with a detected fault at every point
    for scheme, frame in ends.groupby("scheme"):
        at_points = frame.drop_duplicates(["point", "replication"]).groupby("replication").size()
        reps_at[scheme] = set(at_points.index[at_points.to_numpy() == len(points)].tolist())
    one_per_rep = bool((ends.groupby(["scheme", "point", "replication"]).size() == 1).all())
    cube: dict[tuple[str, int], dict[int, np.ndarray]] = {}
    if not one_per_rep:  # only then read per group (a Python loop over every replication)
        for (scheme, point, rep), frame in ends.groupby(["scheme", "point", "replication"]):
            cube.setdefault((scheme, point), {})[rep] = frame["latency_ms"].to_numpy()

    all_reps = np.sort(ends["replication"].unique())
    matrices = {}
    if one_per_rep:  # one fault per replication: a (point x replication) matrix per scheme
        for scheme, frame in ends.groupby("scheme"):
            matrices[scheme] = (
                frame.pivot(index="point", columns="replication", values="latency_ms")
                .reindex(index=points, columns=all_reps)
                .to_numpy()
            )

    def curves(scheme: str, chosen: np.ndarray) -> np.ndarray:
        """The curve of each row of ``chosen`` (a set of replications): resample x point."""
        if one_per_rep:  # every resample at once, reduced along the replication axis
            sub = matrices[scheme][:, np.searchsorted(all_reps, chosen)]  # point x row x rep
            values = sub.mean(axis=2) if statistic == "mean" else np.quantile(sub, 0.95, axis=2)
            return values.T
        out = []
        for row in chosen:
            per_point = [np.concatenate([cube[(scheme, p)][r] for r in row]) for p in points]
            out.append(
                [v.mean() if statistic == "mean" else np.quantile(v, 0.95) for v in per_point]
            )
        return np.asarray(out)

    result: dict[str, Any] = {"statistic": statistic}
    for name, local in (("B1", "local_motion"), ("B2", "local_task")):
        # the replications both schemes ran at every point: pairs stay paired
        reps = np.array(sorted(reps_at.get(local, set()) & reps_at.get("edge", set())))
        result[f"{name}_replications"] = len(reps)
        if len(reps) == 0:
            result.update(
                {f"{name}_hz": math.nan, f"{name}_ci_hz": None, f"{name}_bootstrap_found": None}
            )
            continue
        local_ms, edge_ms = (curves(scheme, reps[None, :])[0] for scheme in (local, "edge"))
        estimate = _crossing_log(bandwidths, local_ms, edge_ms)
        boots = []
        if len(reps) >= 2 and math.isfinite(estimate) and bootstrap > 0:
            # every resample in one draw: the same replications as one draw per resample
            chosen = rng.choice(reps, size=(bootstrap, len(reps)), replace=True)
            pairs = zip(curves(local, chosen), curves("edge", chosen), strict=True)
            boots = [_crossing_log(bandwidths, lo, ed) for lo, ed in pairs]
        finite = np.asarray([b for b in boots if math.isfinite(b)])
        alpha = (1 - confidence) / 2
        result[f"{name}_hz"] = estimate
        result[f"{name}_ci_hz"] = (
            [float(np.quantile(finite, alpha)), float(np.quantile(finite, 1 - alpha))]
            if len(finite) >= 10
            else None
        )
        result[f"{name}_bootstrap_found"] = len(finite) / bootstrap if boots else None
    return result


def online_table(
    faults: pd.DataFrame, windows: pd.DataFrame, points: pd.DataFrame, confidence: float
) -> pd.DataFrame:
    """Per point and policy: latency, extra latency against the oracle (paired by fault) and
    scheme switches per replication."""
    ends = faults[faults["stage"] == END_TO_END]
    key = ["point", "replication", "ue", "fault"]
    oracle = ends[ends["scheme"] == "oracle"].set_index(key)["latency_ms"]
    rows = []
    for (point, policy), frame in ends.groupby(["point", "scheme"], sort=False):
        paired = frame.set_index(key)["latency_ms"] - oracle.reindex(frame.set_index(key).index)
        paired = paired.dropna().reset_index()
        extra_mean, extra_low, extra_high = (
            pooled_mean_ci(paired["latency_ms"], paired["replication"], confidence)
            if len(paired)
            else (math.nan, math.nan, math.nan)
        )
        w = windows[(windows["point"] == point) & (windows["scheme"] == policy)]
        switches = w.groupby("replication")["switches"].first()
        mean_ms, low_ms, high_ms = pooled_mean_ci(
            frame["latency_ms"], frame["replication"], confidence
        )
        rows.append(
            {
                "point": point,
                "policy": policy,
                "replications": frame["replication"].nunique(),
                "faults": len(frame),
                "mean_ms": mean_ms,
                "mean_ci_low_ms": low_ms,
                "mean_ci_high_ms": high_ms,
                "p95_ms": float(np.quantile(frame["latency_ms"], 0.95)),
                "extra_vs_oracle_ms": extra_mean,
                "extra_ci_low_ms": extra_low,
                "extra_ci_high_ms": extra_high,
                "switches_per_replication": float(switches.mean()) if len(switches) else math.nan,
            }
        )
    return points.merge(pd.DataFrame(rows), on="point", how="right")
