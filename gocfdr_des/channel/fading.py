"""Small-scale fading: Nakagami-m power gain (paper Sec. III-D, Eq. for f_G(g))."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import integrate, special, stats


@lru_cache(maxsize=64)
def _laguerre(m: float) -> tuple[np.ndarray, np.ndarray]:
    return special.roots_genlaguerre(64, m - 1.0)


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

    def ergodic_spectral_efficiency(self, mean_snr: float) -> float:
        """``E[log2(1 + SNR g / Omega)]`` in bit/s/Hz at mean SNR ``mean_snr``.

        Rayleigh (m = 1) in closed form, ``log2(e) e^(1/snr) E1(1/snr)``; otherwise
        generalised Gauss-Laguerre quadrature of the Gamma density (64 nodes) for m > 1, and
        adaptive quadrature for m < 1, where the density is singular at 0.
        """
        if not mean_snr > 0:
            return 0.0
        if self.m == 1.0:
            inv = 1.0 / mean_snr
            if inv > 700:  # e^(1/snr) overflows; log2(1 + x) ~ x / ln 2 at tiny SNR
                return mean_snr / np.log(2.0)
            return float(np.log2(np.e) * np.exp(inv) * special.exp1(inv))
        if self.m < 1.0:  # the Gamma density is singular at 0: adaptive quadrature
            value, _ = integrate.quad(
                lambda g: np.log1p(mean_snr * g / self.omega) * self.pdf(g), 0, np.inf, limit=400
            )
            return float(value / np.log(2.0))
        nodes, weights = _laguerre(self.m)
        gains = nodes / self.m  # g / Omega for x ~ Gamma(m, 1)
        values = np.log1p(mean_snr * gains) / np.log(2.0)
        return float(weights @ values / special.gamma(self.m))

    def as_scipy(self) -> stats.rv_continuous:
        return stats.gamma(a=self.m, scale=self.omega / self.m)

    def __repr__(self) -> str:
        return f"NakagamiPowerGain(m={self.m:g}, Omega={self.omega:g})"
