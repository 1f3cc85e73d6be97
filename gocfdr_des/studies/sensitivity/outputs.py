"""Evaluate a scenario's reference outputs at one set of input values.

The scenario's data (bases merged) is copied, the inputs are set at their dotted keys, the
``sensitivity`` section is removed and ``replications.count`` set to the analysis's
reduced count; the copy is validated and expanded like any scenario file. Outputs:

* FDR scenarios: every sweep point is simulated (the same seed, hence the same random
  streams, in every evaluation: common random numbers) and each reference comparison is
  computed as in ``fdr_comparison.csv`` (:func:`gocfdr_des.studies.fdr.tables.comparisons`);
* latency scenarios: the closed forms of Sec. IV-C, no simulation: each Table II cell from
  :func:`~gocfdr_des.offloading.latency.detection_breakdown_s` /
  :func:`~gocfdr_des.offloading.latency.detection_latency_s` (ms) and B1/B2 from
  :func:`~gocfdr_des.offloading.thresholds.offloading_thresholds` (MHz).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from gocfdr_des.scenario.loader import Scenario, scenario_from_raw, set_dotted
from gocfdr_des.scenario.reference import Reference, load_reference, threshold_name


@dataclass(frozen=True)
class EvaluationPayload:
    """What a worker needs for one evaluation (picklable)."""

    index: int
    phase: str
    label: str
    values: dict[str, float]
    raw: dict[str, Any]
    source: str
    replications: int
    outputs: tuple[str, ...]


def reference_of(scenario: Scenario) -> Reference | None:
    ref = scenario.spec.report.reference
    return load_reference(scenario.base_dir / ref) if ref else None


def available_outputs(scenario: Scenario) -> dict[str, float | None]:
    """Output name -> paper value, for every numeric entry of the scenario's reference."""
    reference = reference_of(scenario)
    return reference.numeric_outputs() if reference is not None else {}


def evaluated_scenario(payload: EvaluationPayload) -> Scenario:
    data = copy.deepcopy(payload.raw)
    data.pop("sensitivity", None)
    data.setdefault("replications", {})
    data["replications"] = {**(data["replications"] or {}), "count": payload.replications}
    for key, value in payload.values.items():
        set_dotted(data, key, value, path=f"sensitivity.inputs.{key}")
    return scenario_from_raw(data, Path(payload.source), limits=False)


def output_values(scenario: Scenario, names: tuple[str, ...]) -> dict[str, float]:
    """The named outputs of one evaluated scenario."""
    reference = reference_of(scenario)
    assert reference is not None
    if scenario.spec.fdr is not None:
        return _fdr_outputs(scenario, reference, names)
    return _latency_outputs(scenario, reference, names)


def _fdr_outputs(scenario: Scenario, reference: Reference, names: tuple[str, ...]) -> dict:
    from gocfdr_des.studies.fdr.point import simulate_fdr_point
    from gocfdr_des.studies.fdr.tables import comparisons
    from gocfdr_des.studies.sweep import PointPayload

    items = [c.model_dump() for c in reference.comparisons if c.name in names]
    frames = [simulate_fdr_point(PointPayload(p.index, p.spec, False)) for p in scenario.points]
    rows = pd.concat(frames, ignore_index=True)
    faults = rows[rows["kind"] == "fdr_fault"].reset_index(drop=True)
    table = comparisons(faults, items, scenario.spec.seed)
    found = dict(zip(table["comparison"], table["this_model_percent"], strict=True))
    return {n: float(found.get(n, float("nan"))) for n in names}


def _latency_outputs(scenario: Scenario, reference: Reference, names: tuple[str, ...]) -> dict:
    from gocfdr_des.offloading.latency import detection_breakdown_s, detection_latency_s
    from gocfdr_des.offloading.thresholds import offloading_thresholds

    spec = scenario.spec
    out: dict[str, float] = {}
    wanted = set(names)
    for cell in reference.cells:
        if cell.name not in wanted:
            continue
        if cell.stage == "end_to_end":
            value = detection_latency_s(spec, cell.scheme, cell.bandwidth_hz)
        else:
            value = detection_breakdown_s(spec, cell.scheme, cell.bandwidth_hz)[cell.stage]
        out[cell.name] = 1e3 * value
    if wanted & {threshold_name("B1"), threshold_name("B2")}:
        thresholds = offloading_thresholds(spec)
        out[threshold_name("B1")] = thresholds.b1_hz / 1e6
        out[threshold_name("B2")] = thresholds.b2_hz / 1e6
    return {n: out[n] for n in names}


def evaluate(payload: EvaluationPayload) -> pd.DataFrame:
    """One evaluation (runs in the workers): one row per output, with the input values."""
    values = output_values(evaluated_scenario(payload), payload.outputs)
    base = {"evaluation": payload.index, "phase": payload.phase, "label": payload.label}
    inputs = {f"input:{k}": v for k, v in payload.values.items()}
    return pd.DataFrame(
        [{**base, **inputs, "output": name, "value": value} for name, value in values.items()]
    )
