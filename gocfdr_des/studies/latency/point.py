"""One sweep point: every scheme, every replication, as one tidy DataFrame.

This is the function the executors ship to workers, so it takes a picklable payload and
returns plain data. Rows carry a ``kind``: ``fault`` (one per fault and stage), ``ue`` (per
replication and UE counters), and, for replication 0 only, ``trace`` and ``frame``.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np
import pandas as pd

from gocfdr_des.errors import ScenarioError
from gocfdr_des.offloading.scheme_costs import DetectionModel
from gocfdr_des.results.statistics import precision_reached
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.sim.cell import CellRun
from gocfdr_des.sim.engine import run_cell
from gocfdr_des.studies.sweep import PointPayload
from gocfdr_des.vocabulary import END_TO_END_STAGE, FRAME_WAIT_STAGE, QUEUEING_STAGE


def _stage_row(
    common: dict[str, Any],
    stage: str,
    location: str,
    latency_s: float,
    analytic_s: float,
    representation: str | None = None,
    payload_bytes: float | None = None,
) -> dict[str, Any]:
    return {
        **common,
        "stage": stage,
        "location": location,
        "representation": representation,
        "latency_ms": latency_s * 1e3,
        "analytic_ms": analytic_s * 1e3,
        "payload_bytes": payload_bytes,
    }


def _fault_rows(cell: CellRun, base: dict[str, Any], analytic_s: dict[str, float]) -> list[dict]:
    rows: list[dict] = []
    for fault in cell.faults:
        frame = fault.frame
        if frame is None:
            continue
        common = {
            **base,
            "kind": "fault",
            "ue": fault.ue,
            "fault": fault.index,
            "level": fault.level,
            "fault_time_s": fault.time_s,
            "detecting_frame": frame.index,
        }

        row = partial(_stage_row, common)
        rows.append(row(FRAME_WAIT_STAGE, "camera", frame.capture_s - fault.time_s, 0.0))
        queueing_s = (frame.admitted_s or frame.capture_s) - frame.capture_s
        for t in frame.steps:
            queueing_s += t.start_s - t.request_s
            rows.append(
                row(
                    t.stage,
                    t.location,
                    t.end_s - t.start_s,
                    analytic_s.get(t.stage, 0.0),
                    t.representation,
                    t.payload_bytes,
                )
            )
        rows.append(row(QUEUEING_STAGE, "all", queueing_s, 0.0))
        assert frame.done_s is not None
        total_analytic = sum(analytic_s.get(t.stage, 0.0) for t in frame.steps)
        rows.append(row(END_TO_END_STAGE, "all", frame.done_s - fault.time_s, total_analytic))
    return rows


def _ue_rows(cell: CellRun, base: dict[str, Any]) -> list[dict]:
    rows = []
    for pipeline, distance_m in zip(cell.ues, cell.distances_m, strict=True):
        rows.append(
            {
                **base,
                "kind": "ue",
                "ue": pipeline.ue,
                "distance_m": distance_m,
                "shadowing_db": pipeline.radio.shadowing_db,
                "frames_captured": pipeline.captured,
                "frames_dropped": pipeline.dropped,
                "frames_processed": pipeline.processed,
                "faults": len(pipeline.faults),
                "undetected": sum(f.frame is None for f in pipeline.faults),
                "blocks_served": pipeline.radio.blocks_served,
                "blocks_in_outage": pipeline.radio.blocks_in_outage,
            }
        )
    return rows


def _trace_rows(cell: CellRun, base: dict[str, Any]) -> list[dict]:
    rows = []
    for pipeline in cell.ues:
        for frame in pipeline.frames:
            rows.append(
                {
                    **base,
                    "kind": "frame",
                    "ue": frame.ue,
                    "frame": frame.index,
                    "capture_s": frame.capture_s,
                    "shows_fault": frame.shows_fault,
                    "admitted_s": frame.admitted_s,
                    "done_s": frame.done_s,
                    "dropped": frame.dropped,
                }
            )
            for t in frame.steps:
                rows.append(
                    {
                        **base,
                        "kind": "trace",
                        "ue": frame.ue,
                        "frame": frame.index,
                        "stage": t.stage,
                        "location": t.location,
                        "resource": t.resource,
                        "request_s": t.request_s,
                        "start_s": t.start_s,
                        "end_s": t.end_s,
                        "payload_bytes": t.payload_bytes,
                        "representation": t.representation,
                    }
                )
    return rows


def _replication_counts(spec: ScenarioSpec):
    reps = spec.replications
    if not reps.precision_driven:
        yield reps.count
        return
    done = 0
    while done < reps.max_count:
        step = min(
            reps.batch if done >= reps.min_count else reps.min_count - done, reps.max_count - done
        )
        yield step
        done += step


def _online_rows(payload: PointPayload) -> list[dict]:
    """Online Algorithm 1: every policy in every replication (scheme column = policy)."""
    from gocfdr_des.sim.online import POLICIES, run_online

    spec = payload.spec
    rows: list[dict] = []
    for policy in POLICIES:
        for replication in range(spec.replications.count):
            base = {"point": payload.index, "scheme": policy, "replication": replication}
            online = run_online(spec, policy, replication)
            rows.extend(_fault_rows(online.cell, base, {}))
            rows.extend(_ue_rows(online.cell, base))
            rows.extend(
                {
                    **base,
                    "kind": "window",
                    "time_s": w.time_s,
                    "true_bandwidth_hz": w.true_bandwidth_hz,
                    "estimated_bandwidth_hz": w.estimated_bandwidth_hz,
                    "chosen_scheme": w.scheme,
                    "switches": online.switches,
                }
                for w in online.windows
            )
    return rows


def simulate_point(payload: PointPayload) -> pd.DataFrame:
    """Run every replication of the payload's schemes (all of the point's by default).

    Schemes share no state and draw from the same named streams whatever else runs, so a
    point split into one task per scheme gives the rows of the whole point, scheme by scheme.
    """
    spec = payload.spec
    if spec.online is not None:
        return pd.DataFrame(_online_rows(payload))
    model = DetectionModel(spec)
    rows: list[dict] = []
    reps_cfg = spec.replications
    for scheme in payload.schemes or spec.schemes:
        analytic_s = {c.step.stage: c.duration_s for c in model.costed_steps(scheme)}
        rep_means: list[float] = []
        replication = 0
        for count in _replication_counts(spec):
            for _ in range(count):
                base = {"point": payload.index, "scheme": scheme, "replication": replication}
                cell = run_cell(
                    spec,
                    scheme,
                    replication,
                    record_frames=payload.record_trace and replication == 0,
                )
                if spec.cell.faults.process == "single" and cell.undetected:
                    bandwidth = spec.channel.uplink.bandwidth_hz
                    raise ScenarioError(
                        f"scheme {scheme!r} at {bandwidth:g} Hz detected no fault within the "
                        f"horizon ({spec.simulation.horizon_s:g} s after the fault); raise it",
                        path="simulation.horizon",
                    )
                fault_rows = _fault_rows(cell, base, analytic_s)
                rows.extend(fault_rows)
                rows.extend(_ue_rows(cell, base))
                if payload.record_trace and replication == 0:
                    rows.extend(_trace_rows(cell, base))
                ends = [r["latency_ms"] for r in fault_rows if r["stage"] == END_TO_END_STAGE]
                if ends:
                    rep_means.append(float(np.mean(ends)))
                replication += 1
            if reps_cfg.precision_driven and precision_reached(
                np.asarray(rep_means) / 1e3,
                rel_half_width=reps_cfg.target_rel_half_width,
                abs_half_width=reps_cfg.target_abs_half_width_s,
                min_n=reps_cfg.min_count,
            ):
                break
    return pd.DataFrame(rows)
