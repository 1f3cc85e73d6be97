from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, stats

from gocfdr_des.channel import NakagamiPowerGain


@pytest.mark.parametrize(("m", "omega"), [(0.5, 1.0), (1.0, 1.0), (2.5, 0.7), (8.0, 3.0)])
def test_pdf_normalised_with_mean_omega(m: float, omega: float) -> None:
    fading = NakagamiPowerGain(m, omega)
    total, _ = integrate.quad(fading.pdf, 0, np.inf)
    mean, _ = integrate.quad(lambda g: g * fading.pdf(g), 0, np.inf)
    assert total == pytest.approx(1.0, rel=1e-6)
    assert mean == pytest.approx(omega, rel=1e-6)
    assert fading.mean == omega


def test_rayleigh_power_gain_is_exponential() -> None:
    fading = NakagamiPowerGain(1.0, 2.0)
    g = np.linspace(0.01, 10, 50)
    np.testing.assert_allclose(fading.pdf(g), np.exp(-g / 2.0) / 2.0, rtol=1e-12)
    np.testing.assert_allclose(fading.cdf(g), 1 - np.exp(-g / 2.0), rtol=1e-12)


def test_cdf_matches_scipy_gamma() -> None:
    fading = NakagamiPowerGain(3.0, 1.5)
    g = np.linspace(0.0, 6.0, 31)
    np.testing.assert_allclose(fading.cdf(g), stats.gamma(a=3.0, scale=0.5).cdf(g), atol=1e-12)


def test_sample_uses_passed_generator() -> None:
    fading = NakagamiPowerGain(2.0, 1.0)
    a = fading.sample(np.random.default_rng(7), size=200_000)
    b = fading.sample(np.random.default_rng(7), size=200_000)
    np.testing.assert_array_equal(a, b)
    assert a.mean() == pytest.approx(1.0, rel=0.01)
    assert a.var() == pytest.approx(fading.variance, rel=0.02)


@pytest.mark.parametrize(("m", "omega"), [(0.4, 1.0), (1.0, 0.0)])
def test_invalid_parameters(m: float, omega: float) -> None:
    with pytest.raises(ValueError, match="must be"):
        NakagamiPowerGain(m, omega)


def test_repr_is_readable() -> None:
    assert repr(NakagamiPowerGain(1, 1)) == "NakagamiPowerGain(m=1, Omega=1)"


@pytest.mark.parametrize("m", [0.5, 1.0, 2.0, 5.0])
@pytest.mark.parametrize("snr", [0.1, 10.0, 1e4])
def test_ergodic_spectral_efficiency_matches_integration(m: float, snr: float) -> None:
    fading = NakagamiPowerGain(m, 1.0)
    expected, _ = integrate.quad(
        lambda g: np.log2(1 + snr * g) * fading.pdf(g), 0, np.inf, limit=400
    )
    assert fading.ergodic_spectral_efficiency(snr) == pytest.approx(expected, rel=2e-3)
