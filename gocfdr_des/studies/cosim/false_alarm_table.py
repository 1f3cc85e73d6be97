"""The co-simulation's false alarms per point: how many, how many stopped the robot, and
what each cost (gocfdr_des/cosim/false_alarm_response.py)."""

from __future__ import annotations

import pandas as pd

from gocfdr_des.studies.cosim.tables import false_alarm_columns
from gocfdr_des.studies.cosim.variant_gaps import row_label

__all__ = ["false_alarm_markdown"]


def false_alarm_markdown(episodes: pd.DataFrame) -> str:
    """Per point with any false alarm: episodes, alarms per episode and per 100 processed
    frames, the share acted on, the robot's mean halt per acted alarm, and the episodes'
    success ("" when no episode raised one)."""
    if "false_alarms" not in episodes.columns or not episodes["false_alarms"].sum():
        return ""
    lines = [
        "| framework | task | episodes | alarms / episode | alarms / 100 frames | acted | "
        "halt / acted alarm (s) | simulated time / episode (s) | success |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for _, group in episodes.groupby("point", sort=True):
        raised = int(group["false_alarms"].sum())
        if not raised:
            continue
        first, n = group.iloc[0], len(group)
        means = false_alarm_columns(group)  # the summary's per-point columns
        acted = round(means["false_alarms_acted_mean"] * n)
        halt = means["false_alarm_halt_mean_s"]
        frames = int(group["frames_processed"].sum())
        lines.append(
            f"| {row_label(first)} | {first['task']} | {n} | "
            f"{means['false_alarms_mean']:.1f} | {100 * raised / frames:.1f} | {acted}/{raised} | "
            f"{halt if halt is not None else float('nan'):.3f} | "
            f"{group['sim_time_s'].mean():.1f} | "
            f"{int(group['success'].astype(bool).sum())}/{n} |"
        )
    return "\n".join(lines) + "\n"
