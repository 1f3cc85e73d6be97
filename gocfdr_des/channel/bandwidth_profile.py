"""Available bandwidth over time: constant, or piecewise constant (steps, random walks)."""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BandwidthProfile:
    """Piecewise-constant bandwidth: ``values_hz[i]`` holds from ``times_s[i]`` on."""

    times_s: tuple[float, ...]
    values_hz: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.times_s) != len(self.values_hz) or not self.times_s:
            raise ValueError("a bandwidth profile needs equally many (>= 1) times and values")
        if self.times_s[0] != 0.0:
            raise ValueError(f"a bandwidth profile starts at 0 s, not {self.times_s[0]!r} s")
        if any(b <= a for a, b in zip(self.times_s, self.times_s[1:], strict=False)):
            raise ValueError(f"bandwidth profile times {self.times_s} must increase")
        if any(not v > 0 for v in self.values_hz):
            raise ValueError(f"bandwidth profile values {self.values_hz} must be > 0 Hz")

    @classmethod
    def constant(cls, bandwidth_hz: float) -> BandwidthProfile:
        return cls((0.0,), (bandwidth_hz,))

    @classmethod
    def random_walk(
        cls,
        start_hz: float,
        step_s: float,
        duration_s: float,
        sigma_db: float,
        low_hz: float,
        high_hz: float,
        rng: np.random.Generator,
    ) -> BandwidthProfile:
        """A geometric random walk: every ``step_s`` the bandwidth moves by N(0, sigma_db) dB,
        reflected into ``[low_hz, high_hz]``."""
        count = max(1, math.ceil(duration_s / step_s))
        steps_db = rng.normal(0.0, sigma_db, size=count - 1)
        lo_db, hi_db = 10 * math.log10(low_hz), 10 * math.log10(high_hz)
        level_db = 10 * math.log10(start_hz)
        values = [start_hz]
        for step in steps_db:
            level_db += step
            if level_db > hi_db:
                level_db = 2 * hi_db - level_db
            if level_db < lo_db:
                level_db = 2 * lo_db - level_db
            level_db = min(max(level_db, lo_db), hi_db)
            values.append(10 ** (level_db / 10))
        return cls(tuple(i * step_s for i in range(count)), tuple(values))

    @property
    def is_constant(self) -> bool:
        return len(self.times_s) == 1

    def value_at(self, time_s: float) -> float:
        return self.values_hz[bisect.bisect_right(self.times_s, time_s + 1e-12) - 1]

    def next_change_s(self, time_s: float) -> float:
        i = bisect.bisect_right(self.times_s, time_s + 1e-12)
        return self.times_s[i] if i < len(self.times_s) else math.inf
