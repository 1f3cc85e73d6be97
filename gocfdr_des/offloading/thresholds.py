"""Offloading thresholds B1/B2 (paper Sec. IV-C): where edge computing starts to win.

B1 is the bandwidth where local computing for motion-level faults costs as much as edge
computing, B2 the same for task-level faults. Each difference ``t_edge(B) - t_local(B)`` is
``dPsi / R(B) - dt_compute`` with ``R`` increasing in ``B``, so each has at most one root,
found by Brent's method on ``log10 B``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from scipy.optimize import brentq

from gocfdr_des.offloading.latency import model_latency_s
from gocfdr_des.offloading.scheme_costs import DetectionModel
from gocfdr_des.scenario.schema import ScenarioSpec


@dataclass(frozen=True)
class Crossing:
    """Where edge computing starts to beat a local scheme.

    ``bandwidth_hz`` is the root, ``0.0`` if edge wins over the whole search range, and
    ``inf`` if the local scheme wins over the whole range.
    """

    bandwidth_hz: float
    local_scheme: str
    note: str

    @property
    def found(self) -> bool:
        return 0.0 < self.bandwidth_hz < math.inf


def crossing_bandwidth(
    edge_minus_local_s: Callable[[float], float], lo_hz: float, hi_hz: float, local_scheme: str
) -> Crossing:
    """Root of ``edge_minus_local_s`` in ``[lo_hz, hi_hz]`` (searched on a log scale)."""
    f_lo, f_hi = edge_minus_local_s(lo_hz), edge_minus_local_s(hi_hz)
    if f_lo <= 0 and f_hi <= 0:
        return Crossing(0.0, local_scheme, f"edge is faster over {lo_hz:g}-{hi_hz:g} Hz")
    if f_lo > 0 and f_hi > 0:
        return Crossing(
            math.inf, local_scheme, f"{local_scheme} is faster over {lo_hz:g}-{hi_hz:g} Hz"
        )
    root_log = brentq(
        lambda x: edge_minus_local_s(10.0**x), math.log10(lo_hz), math.log10(hi_hz), xtol=1e-12
    )
    return Crossing(10.0**root_log, local_scheme, "crossing found")


@dataclass(frozen=True)
class Thresholds:
    b1: Crossing  # local_motion vs edge
    b2: Crossing  # local_task vs edge

    @property
    def b1_hz(self) -> float:
        return self.b1.bandwidth_hz

    @property
    def b2_hz(self) -> float:
        return self.b2.bandwidth_hz


def offloading_thresholds(spec: ScenarioSpec) -> Thresholds:
    """B1 and B2 of a scenario point (independent of its own bandwidth setting)."""
    lo, hi = spec.thresholds.search_min_hz, spec.thresholds.search_max_hz
    model = DetectionModel(spec)

    def diff(local: str) -> Callable[[float], float]:
        return lambda b: model_latency_s(model, "edge", b) - model_latency_s(model, local, b)

    return Thresholds(
        b1=crossing_bandwidth(diff("local_motion"), lo, hi, "local_motion"),
        b2=crossing_bandwidth(diff("local_task"), lo, hi, "local_task"),
    )
