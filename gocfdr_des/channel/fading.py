"""Small-scale fading: Nakagami-m power gain (paper Sec. III-D, Eq. for f_G(g))."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special, stats


@dataclass(frozen=True)
class NakagamiPowerGain:
    """Power gain ``g ~ Gamma(shape=m, scale=Omega/m)`` of a Nakagami-m channel.

    pdf ``f_G(g) = g^(m-1) / Gamma(m) * (m/Omega)^m * exp(-m g / Omega)`` (paper Sec. III-D);
    ``E[g] = Omega``; ``m = 1`` is Rayleigh fading (exponential power gain).
    """

    m: float = 1.0
    omega: float = 1.0

    def __post_init__(self) -> None:
        if not self.m >= 0.5:
            raise ValueError(f"Nakagami shape m={self.m!r} must be >= 0.5")
        if not self.omega > 0:
            raise ValueError(f"Nakagami scale Omega={self.omega!r} must be > 0")

    @property
    def mean(self) -> float:
        """``E[g] = Omega``."""
        return self.omega

    @property
    def variance(self) -> float:
        """``Var[g] = Omega^2 / m``."""
        return self.omega**2 / self.m

    def pdf(self, g: float | np.ndarray) -> float | np.ndarray:
        """Density of the power gain (paper Sec. III-D)."""
        g = np.asarray(g, dtype=float)
        m, om = self.m, self.omega
        with np.errstate(divide="ignore", invalid="ignore"):
            log_pdf = (m - 1) * np.log(g) - special.gammaln(m) + m * np.log(m / om) - m * g / om
        out = np.where(g > 0, np.exp(log_pdf), 0.0)
        return float(out) if out.ndim == 0 else out

    def cdf(self, g: float | np.ndarray) -> float | np.ndarray:
        """``P(G <= g)`` = regularized lower incomplete gamma ``P(m, m g / Omega)``."""
        out = special.gammainc(
            self.m, self.m * np.maximum(np.asarray(g, dtype=float), 0) / self.omega
        )
        return float(out) if np.ndim(out) == 0 else out

    def sample(self, rng: np.random.Generator, size: int | None = None) -> float | np.ndarray:
        """Draw power gains from ``rng`` (passed in; never a global stream)."""
        return rng.gamma(self.m, self.omega / self.m, size=size)

    def as_scipy(self) -> stats.rv_continuous:
        return stats.gamma(a=self.m, scale=self.omega / self.m)

    def __repr__(self) -> str:
        return f"NakagamiPowerGain(m={self.m:g}, Omega={self.omega:g})"
