"""Algorithm 1 (paper Sec. IV-C): local, hybrid or edge detection per fault level from B1/B2.

The thresholds themselves come from :mod:`gocfdr_des.offloading.thresholds`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from gocfdr_des.offloading.thresholds import Thresholds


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
