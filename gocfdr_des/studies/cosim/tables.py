"""Co-simulation tables from episode rows (reads results only)."""

from __future__ import annotations

from typing import Any

import pandas as pd

from gocfdr_des.results.statistics import mean_ci_columns, wilson_interval

GROUP = ["point", "framework", "task", "level", "variant"]


def cosim_summary(episodes: pd.DataFrame, confidence: float) -> pd.DataFrame:
    """Per point: success rate (Wilson), collisions, time means with Student-t CIs."""
    rows = []
    for _, group in episodes.groupby("point", sort=True):
        first = group.iloc[0]
        row: dict[str, Any] = {c: first[c] for c in GROUP if c in group.columns}
        n = len(group)
        wins = int(group["success"].astype(bool).sum())
        rate = wilson_interval(wins, n, confidence)
        row.update(
            {
                "episodes": n,
                "successes": wins,
                "success_rate": rate.p,
                "success_low": rate.low,
                "success_high": rate.high,
                "collisions": int(group["collision"].astype(bool).sum()),
                "detected": int(group["detected"].astype(bool).sum()),
            }
        )
        for metric in ("fdr", "detection", "stop", "execution"):
            values = pd.to_numeric(group[f"{metric}_s"], errors="coerce").dropna().to_numpy()
            if len(values):
                row.update(mean_ci_columns(values, metric, confidence))
        row["rounds_mean"] = float(group["rounds"].mean())
        row["attempts_mean"] = float(group["attempts"].mean())
        row["sim_time_mean_s"] = float(group["sim_time_s"].mean())
        row.update(false_alarm_columns(group))
        rows.append(row)
    return pd.DataFrame(rows)


def false_alarm_columns(group: pd.DataFrame) -> dict[str, float | None]:
    """False alarms per episode, the share acted on, and the robot's halt per acted one."""
    if "false_alarms" not in group.columns:
        return {}
    raised = float(group["false_alarms"].sum())
    acted = float(group.get("false_alarms_acted", pd.Series([0.0])).sum())
    halt = float(group.get("false_alarm_halt_s", pd.Series([0.0])).sum())
    return {
        "false_alarms_mean": raised / len(group),
        "false_alarms_acted_mean": acted / len(group),
        "false_alarm_halt_mean_s": halt / acted if acted else None,
    }


def cosim_breakdown(summary: pd.DataFrame, points: pd.DataFrame) -> pd.DataFrame:
    """Tidy means per point (ms): detection (fault to verdict), stop (fault to the stop's
    arrival), execution (recovery motions) and ``end_to_end`` (FDR time)."""
    rows = []
    merged = summary.merge(points[["point", "bandwidth_hz"]], on="point", how="left")
    for _, r in merged.iterrows():
        common = {c: r[c] for c in (*GROUP, "bandwidth_hz") if c in r.index}
        for stage, column in (
            ("detection", "detection_mean_s"),
            ("stop", "stop_mean_s"),
            ("execution", "execution_mean_s"),
            ("end_to_end", "fdr_mean_s"),
        ):
            value = r.get(column)
            rows.append(
                {
                    **common,
                    "scheme": r.get("framework"),
                    "stage": stage,
                    "latency_ms": None if value is None or pd.isna(value) else float(value) * 1e3,
                    "success_rate": r["success_rate"],
                }
            )
    return pd.DataFrame(rows)
