"""The evaluations of a sensitivity analysis: nominal, one-at-a-time and a global design.

Every input's range maps the unit interval onto its values (uniform, log-uniform, or
triangular with its mode at the nominal). The designs are built in the unit hypercube by
SALib (Morris trajectories, Saltelli/Sobol' samples), seeded from the named stream
``("sensitivity", method)`` of the scenario seed, and mapped through each input's inverse
distribution. Evaluations:

* ``nominal``: every input at the scenario's own value;
* ``tornado``: each input at its low, then its high, the others at nominal;
* ``morris`` / ``sobol``: the global design's rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from gocfdr_des import rng
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.scenario.sensitivity_schema import SensitivityInput, resolved_number, to_number


@dataclass(frozen=True)
class InputRange:
    """One input: its dotted key, nominal, range and distribution (SI numbers)."""

    key: str
    nominal: float
    low: float
    high: float
    distribution: str
    integer: bool
    note: str

    def value(self, u: float) -> float:
        """The value at unit coordinate ``u`` (the inverse CDF of the distribution)."""
        u = min(max(float(u), 0.0), 1.0)
        if self.distribution == "log_uniform":
            x = math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        elif self.distribution == "triangular":
            c = (self.nominal - self.low) / (self.high - self.low)
            x = float(stats.triang.ppf(u, c, loc=self.low, scale=self.high - self.low))
        else:
            x = self.low + u * (self.high - self.low)
        return float(round(x)) if self.integer else x


@dataclass(frozen=True)
class Evaluation:
    """One set of input values to evaluate the outputs at."""

    index: int
    phase: str  # nominal, tornado, morris, sobol, verify
    label: str
    values: dict[str, float]


def input_ranges(spec: ScenarioSpec) -> list[InputRange]:
    config = spec.sensitivity
    assert config is not None
    dump = spec.model_dump(by_alias=True, mode="json")
    out = []
    for key, item in config.inputs.items():
        item: SensitivityInput
        nominal = resolved_number(dump, key)
        assert nominal is not None  # the schema checked it
        path = f"sensitivity.inputs.{key}"
        out.append(
            InputRange(
                key=key,
                nominal=nominal,
                low=to_number(item.low, path=f"{path}.low"),
                high=to_number(item.high, path=f"{path}.high"),
                distribution=item.distribution,
                integer=item.integer,
                note=item.note,
            )
        )
    return out


def problem(ranges: list[InputRange]) -> dict:
    """The SALib problem in the unit hypercube."""
    return {
        "num_vars": len(ranges),
        "names": [r.key for r in ranges],
        "bounds": [[0, 1]] * len(ranges),
    }


def global_seed(spec: ScenarioSpec) -> int:
    method = spec.sensitivity.method if spec.sensitivity else "morris"
    return int(rng.seed_sequence(spec.seed, "sensitivity", method).generate_state(1)[0])


def unit_design(spec: ScenarioSpec, ranges: list[InputRange]) -> np.ndarray:
    """The global design's rows in the unit hypercube (SALib)."""
    config = spec.sensitivity
    assert config is not None
    seed = global_seed(spec)
    if config.method == "morris":
        from SALib.sample import morris

        return morris.sample(
            problem(ranges), config.morris.trajectories, num_levels=config.morris.levels, seed=seed
        )
    from SALib.sample import sobol

    return sobol.sample(problem(ranges), config.sobol.samples, calc_second_order=False, seed=seed)


def evaluations(spec: ScenarioSpec) -> tuple[list[Evaluation], np.ndarray]:
    """Every evaluation in run order, and the global design in unit coordinates."""
    ranges = input_ranges(spec)
    nominal = {r.key: r.nominal for r in ranges}
    out = [Evaluation(0, "nominal", "nominal", dict(nominal))]
    for r in ranges:
        for end, value in (("low", r.low), ("high", r.high)):
            value = float(round(value)) if r.integer else value
            out.append(Evaluation(len(out), "tornado", f"{r.key}={end}", {**nominal, r.key: value}))
    unit = unit_design(spec, ranges)
    method = spec.sensitivity.method  # type: ignore[union-attr]
    for row in unit:
        values = {r.key: r.value(u) for r, u in zip(ranges, row, strict=True)}
        out.append(Evaluation(len(out), method, f"{method} {len(out)}", values))
    return out, unit
