"""Sweep expansion: explicit lists, ``linspace`` and ``logspace`` over dotted keys.

``grid`` takes the cartesian product of its keys (first key slowest); ``zip`` advances its
keys in lock-step (all the same length); both together give grid x zip.

``linspace`` and ``logspace`` take ``start`` and ``stop`` as the values themselves, with
their units (``logspace: {start: 1 MHz, stop: 1 GHz, num: 31}``), not as exponents; a
logspace whose start and stop are bare numbers below 30 with no unit looks like exponents
and is refused with that hint. ``num`` and the number of points of the whole sweep are capped
at ``max_points`` (:data:`gocfdr_des.scenario.limits.MAX_SWEEP_POINTS` unless limits are
lifted), checked before any list is built.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from gocfdr_des import units
from gocfdr_des.errors import ScenarioError
from gocfdr_des.scenario.limits import MAX_SWEEP_POINTS, check_sweep_size

_RANGE_KEYS = {"start", "stop", "num"}


def _format(value: float, unit: str) -> float | str:
    number = float(f"{value:.12g}")
    return f"{number:g} {unit}" if unit else number


def expand_values(spec: Any, *, path: str, max_points: int | None = MAX_SWEEP_POINTS) -> list[Any]:
    """Values of one swept key: a list, or ``{linspace|logspace: {start, stop, num}}``."""
    if isinstance(spec, list):
        if not spec:
            raise ScenarioError("an empty list sweeps nothing", path=path)
        return list(spec)
    if isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in ("linspace", "logspace"):
        kind, body = next(iter(spec.items()))
        if not isinstance(body, dict) or set(body) != _RANGE_KEYS:
            raise ScenarioError(f"{kind} takes exactly the keys start, stop, num", path=path)
        num = body["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise ScenarioError(f"num {num!r} must be an integer >= 1", path=f"{path}.{kind}.num")
        if max_points is not None:
            check_sweep_size(num, path=f"{path}.{kind}.num")
        start, unit = units.split_magnitude_unit(body["start"], path=f"{path}.{kind}.start")
        stop = units.convert_magnitude(body["stop"], unit, path=f"{path}.{kind}.stop")
        if kind == "logspace":
            if not (start > 0 and stop > 0):
                raise ScenarioError(
                    f"logspace needs start and stop > 0 (got {body['start']!r}, {body['stop']!r})",
                    path=path,
                )
            if not unit and all(
                isinstance(body[k], int | float) and abs(body[k]) < 30 for k in ("start", "stop")
            ):
                raise ScenarioError(
                    f"logspace takes the values themselves with their unit (e.g. start: 1 MHz, "
                    f"stop: 1 GHz), not exponents; start {body['start']!r} and stop "
                    f"{body['stop']!r} have no unit",
                    path=f"{path}.{kind}",
                )
            values = np.geomspace(start, stop, num)
        else:
            values = np.linspace(start, stop, num)
        return [_format(v, unit) for v in values]
    raise ScenarioError(
        "a swept key takes a list of values or {linspace|logspace: {start, stop, num}}", path=path
    )


def expand_sweep(
    sweep: Any, *, source: str, max_points: int | None = MAX_SWEEP_POINTS
) -> list[dict[str, Any]]:
    """The list of override dicts, one per sweep point (one empty dict if nothing is swept)."""
    grid = {
        k: expand_values(v, path=f"sweep.grid.{k}", max_points=max_points)
        for k, v in sweep.grid.items()
    }
    zipped = {
        k: expand_values(v, path=f"sweep.zip.{k}", max_points=max_points)
        for k, v in sweep.zip.items()
    }
    lengths = {len(v) for v in zipped.values()}
    if len(lengths) > 1:
        shown = ", ".join(f"{k}: {len(v)}" for k, v in zipped.items())
        raise ScenarioError(f"zip keys need equal lengths ({shown})", path="sweep.zip")
    overlap = set(grid) & set(zipped)
    if overlap:
        raise ScenarioError(f"keys {sorted(overlap)} are in both grid and zip", path="sweep")
    zip_rows = [dict(zip(zipped, row, strict=True)) for row in zip(*zipped.values(), strict=True)]
    if not zip_rows:
        zip_rows = [{}]
    if max_points is not None:
        check_sweep_size(math.prod(len(v) for v in grid.values()) * len(zip_rows))
    points = []
    for combo in itertools.product(*grid.values()):
        for zip_row in zip_rows:
            points.append({**dict(zip(grid, combo, strict=True)), **zip_row})
    return points
