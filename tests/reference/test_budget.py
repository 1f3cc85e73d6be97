"""Noise, SNR and Shannon transfer time against their closed forms (Sec. III-D, Table I)."""

from __future__ import annotations

import math

import pytest

from gocfdr_des.channel import LinkBudget, NakagamiPowerGain, noise_power_dbm, shannon_rate_bps

TABLE_I = LinkBudget(carrier_hz=3.5e9, distance_m=50.0, tx_power_dbm=24.0)


def test_noise_is_minus_114_dbm_in_1_mhz() -> None:
    assert noise_power_dbm(1e6) == pytest.approx(-114.0, abs=1e-9)


@pytest.mark.parametrize("bandwidth_hz", [1e3, 1e6, 24e6, 431e6, 1e9])
def test_noise_scales_with_bandwidth(bandwidth_hz: float) -> None:
    expected = -174.0 + 10 * math.log10(bandwidth_hz) + 7.0
    assert noise_power_dbm(bandwidth_hz, -174.0, 7.0) == pytest.approx(expected)


def test_shannon_rate_closed_form() -> None:
    assert shannon_rate_bps(1e6, 1.0) == pytest.approx(1e6)
    assert shannon_rate_bps(2e6, 3.0) == pytest.approx(4e6)
    assert shannon_rate_bps(1e6, 2**10 - 1) == pytest.approx(10e6)


def test_table_i_snr_and_rate() -> None:
    point = TABLE_I.at(1e6)
    path_loss = 18.6 + 35.7 * math.log10(50) + 20 * math.log10(3.5)
    assert point.path_loss_db == pytest.approx(path_loss)
    assert point.snr_db == pytest.approx(24.0 - path_loss + 114.0)
    snr = 10 ** (point.snr_db / 10)
    assert point.rate_bps == pytest.approx(1e6 * math.log2(1 + snr))
    assert TABLE_I.rate_bps(1e6) == pytest.approx(point.rate_bps)


def test_transfer_time_is_bits_over_rate() -> None:
    payload_bytes = 1920 * 1080 * 5
    rate = TABLE_I.rate_bps(24e6)
    assert TABLE_I.transfer_time_s(payload_bytes, 24e6) == pytest.approx(payload_bytes * 8 / rate)


def test_mean_fading_gain_scales_snr() -> None:
    doubled = LinkBudget(3.5e9, 50.0, 24.0, fading=NakagamiPowerGain(m=2.0, omega=2.0))
    assert doubled.at(1e6).snr_db - TABLE_I.at(1e6).snr_db == pytest.approx(10 * math.log10(2))


def test_rate_saturates_at_power_limit() -> None:
    # B log2(1 + S/(N0 B)) -> S/N0 log2(e) as B -> infinity
    snr_1hz = 10 ** (TABLE_I.at(1.0).snr_db / 10)
    assert TABLE_I.rate_bps(1e13) == pytest.approx(snr_1hz * math.log2(math.e), rel=1e-2)
    assert TABLE_I.rate_bps(1e13) < snr_1hz * math.log2(math.e)
