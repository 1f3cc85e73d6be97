"""The ``sensitivity:`` section of a scenario: uncertain inputs, outputs, the design.

Each input is a dotted scenario key (as ``sweep.grid`` uses) whose resolved value is a
number, with a range and a distribution over it; the scenario's own value is the nominal
and must lie in the range. Outputs are the names of the scenario's reference entries
(FDR comparisons, Table II cells, thresholds), or ``reference`` for all of them. The runner
(:mod:`gocfdr_des.studies.sensitivity`) evaluates the outputs one-at-a-time at each input's
low and high (tornado) and over a Morris or Sobol design (SALib), every evaluation at
``replications`` runs per point with the same random streams (common random numbers).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from gocfdr_des.scenario.base import StrictModel


class SensitivityInput(StrictModel):
    """One uncertain input: its range and the distribution of the global design over it."""

    low: float | str = Field(description="required; lowest value (a number in SI or a quantity)")
    high: float | str = Field(description="required; highest value")
    distribution: Literal["uniform", "log_uniform", "triangular"] = Field(
        "uniform", description="of the global design; triangular peaks at the nominal"
    )
    integer: bool = Field(False, description="round evaluated values to integers")
    note: str = Field("", description="why this range (source or judgement)")


class MorrisConfig(StrictModel):
    trajectories: int = Field(4, ge=2, description="Morris trajectories r: r (k + 1) runs")
    levels: int = Field(4, ge=2, description="grid levels p of the Morris design")


class SobolConfig(StrictModel):
    samples: int = Field(
        64, ge=8, description="Saltelli base samples N (a power of 2): N (k + 2) runs"
    )


class SensitivityConfig(StrictModel):
    """One-at-a-time (tornado) and global (Morris or Sobol) sensitivity of the outputs."""

    inputs: dict[str, SensitivityInput] = Field(
        min_length=1, description="required; dotted scenario key -> range"
    )
    outputs: Literal["reference"] | list[str] = Field(
        "reference", description="reference entry names, or 'reference' for all"
    )
    replications: int = Field(
        ge=1, description="required; runs per point in each evaluation (reduced for speed)"
    )
    method: Literal["morris", "sobol"] = "morris"
    morris: MorrisConfig = MorrisConfig()
    sobol: SobolConfig = SobolConfig()
    verify_crossings: bool = Field(
        True,
        description="re-evaluate the input value interpolated to reproduce each paper figure",
    )

    @property
    def evaluations(self) -> int:
        """Nominal + tornado (2 per input) + the global design's rows."""
        k = len(self.inputs)
        design = self.morris.trajectories * (k + 1)
        if self.method == "sobol":
            design = self.sobol.samples * (k + 2)
        return 1 + 2 * k + design

    @model_validator(mode="after")
    def _powers_of_two(self) -> SensitivityConfig:
        n = self.sobol.samples
        if self.method == "sobol" and n & (n - 1):
            raise ValueError(f"sobol.samples {n} must be a power of 2 (Saltelli/Sobol' design)")
        return self


def to_number(value: float | str, *, path: str) -> float:
    """A range end as an SI number: a bare number, or one quantity in any known dimension."""
    from gocfdr_des import units
    from gocfdr_des.errors import ScenarioError

    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    for dimension in units.CANONICAL_UNITS:
        try:
            return units.to_canonical(value, dimension, path=path)
        except ScenarioError:
            continue
    raise ScenarioError(f"{value!r} is neither a number nor a quantity with a unit", path=path)


def resolved_number(dump: dict, key: str) -> float | None:
    """The number at dotted ``key`` of a resolved scenario (``model_dump(by_alias=True)``)."""
    node: object = dump
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    if isinstance(node, bool) or not isinstance(node, int | float):
        return None
    return float(node)


def check_inputs(config: SensitivityConfig, dump: dict) -> None:
    """Every input names a numeric scenario value inside its range (errors name the path)."""
    for key, spec in config.inputs.items():
        path = f"sensitivity.inputs.{key}"
        nominal = resolved_number(dump, key)
        if nominal is None:
            raise ValueError(
                f"{path}: {key!r} names no numeric value of the resolved scenario (give the "
                "dotted key of a number, e.g. fdr.goc.round_success_probability)"
            )
        low, high = to_number(spec.low, path=f"{path}.low"), to_number(spec.high, path=path)
        if not low < high:
            raise ValueError(f"{path}: low {low:g} must be below high {high:g}")
        if not low <= nominal <= high:
            raise ValueError(
                f"{path}: the scenario's value {nominal:g} (the nominal) lies outside "
                f"[{low:g}, {high:g}]"
            )
        if spec.distribution == "log_uniform" and low <= 0:
            raise ValueError(f"{path}: a log_uniform range needs low > 0, got {low:g}")
