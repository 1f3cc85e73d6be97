"""Sweep expansion: explicit lists, ``linspace`` and ``logspace`` over dotted keys.

``grid`` takes the cartesian product of its keys (first key slowest); ``zip`` advances its
keys in lock-step (all the same length); both together give grid x zip.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from gocfdr_des import units
from gocfdr_des.errors import ScenarioError

_RANGE_KEYS = {"start", "stop", "num"}


def _format(value: float, unit: str) -> float | str:
    number = float(f"{value:.12g}")
    return f"{number:g} {unit}" if unit else number


def expand_values(spec: Any, *, path: str) -> list[Any]:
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
        start, unit = units.split_magnitude_unit(body["start"], path=f"{path}.{kind}.start")
        stop = units.convert_magnitude(body["stop"], unit, path=f"{path}.{kind}.stop")
        if kind == "logspace":
            if not (start > 0 and stop > 0):
                raise ScenarioError(
                    f"logspace needs start and stop > 0 (got {body['start']!r}, {body['stop']!r})",
                    path=path,
                )
            values = np.geomspace(start, stop, num)
        else:
            values = np.linspace(start, stop, num)
        return [_format(v, unit) for v in values]
    raise ScenarioError(
        "a swept key takes a list of values or {linspace|logspace: {start, stop, num}}", path=path
    )


def expand_sweep(sweep: Any, *, source: str) -> list[dict[str, Any]]:
    """The list of override dicts, one per sweep point (one empty dict if nothing is swept)."""
    grid = {k: expand_values(v, path=f"sweep.grid.{k}") for k, v in sweep.grid.items()}
    zipped = {k: expand_values(v, path=f"sweep.zip.{k}") for k, v in sweep.zip.items()}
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
    points = []
    for combo in itertools.product(*grid.values()):
        for zip_row in zip_rows:
            points.append({**dict(zip(grid, combo, strict=True)), **zip_row})
    return points
