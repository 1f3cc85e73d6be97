"""Offloading thresholds B1/B2 and Algorithm 1 (paper Sec. IV-C).

B1 is the bandwidth where local computing for motion-level faults costs as much as edge
computing, B2 the same for task-level faults. Each difference ``t_edge(B) - t_local(B)`` is
``dPsi / R(B) - dt_compute`` with ``R`` increasing in ``B``, so each has at most one root,
found by Brent's method on ``log10 B``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

from scipy.optimize import brentq

from gocfdr_des.analytic import model_latency_s
from gocfdr_des.detection import DetectionModel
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


@dataclass(frozen=True)
class Decision:
    """Algorithm 1's choice at one bandwidth."""

    bandwidth_hz: float
    task_level_scheme: str
    motion_level_scheme: str

    @property
    def strategy(self) -> str:
        """``local``, ``hybrid`` (task local, motion edge), ``edge``, or ``inverse_hybrid``."""
        task_edge = self.task_level_scheme == "edge"
        motion_edge = self.motion_level_scheme == "edge"
        if task_edge and motion_edge:
            return "edge"
        if not task_edge and not motion_edge:
            return "local"
        return "hybrid" if motion_edge else "inverse_hybrid"


@dataclass(frozen=True)
class OffloadPolicy:
    """Algorithm 1: local for ``B <= B1``, hybrid for ``B1 < B <= B2``, edge for ``B > B2``.

    Applied per fault level (motion-level goes to the edge above B1, task-level above B2),
    which is Algorithm 1 whenever ``B1 < B2`` and still picks the faster scheme otherwise.
    """

    b1_hz: float
    b2_hz: float

    @classmethod
    def from_thresholds(cls, thresholds: Thresholds) -> OffloadPolicy:
        return cls(thresholds.b1_hz, thresholds.b2_hz)

    def choose(self, bandwidth_hz: float) -> Decision:
        return Decision(
            bandwidth_hz,
            task_level_scheme="edge" if bandwidth_hz > self.b2_hz else "local_task",
            motion_level_scheme="edge" if bandwidth_hz > self.b1_hz else "local_motion",
        )

    def regions(self) -> list[dict[str, object]]:
        """Bandwidth intervals with the strategy and the scheme per fault level."""
        cuts = sorted({0.0, self.b1_hz, self.b2_hz, math.inf})
        out = []
        for lo, hi in itertools.pairwise(cuts):
            if lo == hi or lo == math.inf:
                continue
            probe = (
                math.sqrt(lo * hi) if lo > 0 and hi < math.inf else (hi / 2 if lo == 0 else lo * 2)
            )
            decision = self.choose(probe)
            out.append(
                {
                    "from_hz": lo,
                    "to_hz": None if hi == math.inf else hi,
                    "strategy": decision.strategy,
                    "task_level": decision.task_level_scheme,
                    "motion_level": decision.motion_level_scheme,
                }
            )
        return out
