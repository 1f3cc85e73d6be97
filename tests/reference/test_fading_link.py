"""The shared link against closed forms: ergodic capacity, outage, bandwidth sharing."""

from __future__ import annotations

import math

import numpy as np
import pytest
import simpy
from scipy import integrate, special

from gocfdr_des.channel import (
    BandwidthProfile,
    BlockFadingGains,
    LinkBudget,
    NakagamiPowerGain,
    Radio,
    SharedLink,
)
from gocfdr_des.rng import stream

BUDGET = LinkBudget(carrier_hz=3.5e9, distance_m=50.0, tx_power_dbm=24.0)


def _transfer_times(link_kwargs, radios, payloads_bytes, bandwidth_hz=24e6, starts_s=None):
    env = simpy.Environment()
    link = SharedLink(env, BandwidthProfile.constant(bandwidth_hz), **link_kwargs)
    done = {}

    def send(i, radio, payload, start_s):
        if start_s:
            yield env.timeout(start_s)
        record = yield from link.transfer(radio, payload)
        done[i] = record.end_s - record.request_s

    for i, (radio, payload) in enumerate(zip(radios, payloads_bytes, strict=True)):
        env.process(send(i, radio, payload, (starts_s or [0.0] * len(radios))[i]))
    env.run()
    return [done[i] for i in range(len(radios))]


def _fading_radio(m: float, seed: int, coherence_s: float = 1e-3, budget=BUDGET) -> Radio:
    gains = BlockFadingGains(NakagamiPowerGain(m, 1.0), coherence_s, stream(seed, "test"))
    return Radio("ue", budget, gains=gains)


def test_static_lone_transfer_is_shannon() -> None:
    (t,) = _transfer_times({}, [Radio("ue", BUDGET)], [10_368_000])
    assert t == pytest.approx(10_368_000 * 8 / BUDGET.rate_bps(24e6), rel=1e-12)


@pytest.mark.parametrize("bandwidth_hz", [1e6, 24e6, 431e6])
def test_rayleigh_mean_rate_is_ergodic_capacity(bandwidth_hz: float) -> None:
    snr = BUDGET.snr_linear(bandwidth_hz)
    # m = 1: E[log2(1 + snr g)] = log2(e) e^(1/snr) E1(1/snr)
    ergodic_bps = bandwidth_hz * math.log2(math.e) * math.exp(1 / snr) * special.exp1(1 / snr)
    bits = ergodic_bps * 20.0  # about 20 s on air: 20,000 blocks of 1 ms
    (t,) = _transfer_times({}, [_fading_radio(1.0, 11)], [bits / 8], bandwidth_hz)
    assert bits / t == pytest.approx(ergodic_bps, rel=0.01)


@pytest.mark.parametrize("m", [0.5, 2.0, 5.0])
def test_nakagami_mean_rate_is_numerical_ergodic_capacity(m: float) -> None:
    bandwidth_hz = 24e6
    snr = BUDGET.snr_linear(bandwidth_hz)
    fading = NakagamiPowerGain(m, 1.0)
    ergodic, _ = integrate.quad(
        lambda g: math.log2(1 + snr * g) * fading.pdf(g), 0, np.inf, limit=200
    )
    bits = bandwidth_hz * ergodic * 20.0
    (t,) = _transfer_times({}, [_fading_radio(m, 12)], [bits / 8], bandwidth_hz)
    assert bits / t == pytest.approx(bandwidth_hz * ergodic, rel=0.01)


@pytest.mark.parametrize(("m", "target"), [(1.0, 10.0), (1.0, 12.0), (2.0, 11.0)])
def test_fixed_rate_outage_is_incomplete_gamma(m: float, target: float) -> None:
    bandwidth_hz = 24e6
    snr = BUDGET.snr_linear(bandwidth_hz)
    expected = special.gammainc(m, m * (2**target - 1) / (snr * 1.0))
    radio = _fading_radio(m, 13)
    bits = bandwidth_hz * target * 20.0 * (1 - expected)  # about 20,000 blocks
    (t,) = _transfer_times(
        {"rate_mode": "fixed", "target_spectral_efficiency": target},
        [radio],
        [bits / 8],
        bandwidth_hz,
    )
    measured = radio.blocks_in_outage / radio.blocks_served
    n = radio.blocks_served
    assert n > 15_000
    assert abs(measured - expected) < 4 * math.sqrt(expected * (1 - expected) / n) + 1e-3
    # delivered only in good blocks: the duration is the good blocks' airtime plus outages
    assert t == pytest.approx(bits / (bandwidth_hz * target) / (1 - expected), rel=0.03)


def test_ofdma_equal_share_puts_power_in_half_the_band() -> None:
    payload = 5_000_000
    times = _transfer_times(
        {"access": "ofdma"}, [Radio("a", BUDGET), Radio("b", BUDGET)], [payload, payload]
    )
    half = 12e6
    rate = half * math.log2(1 + BUDGET.snr_linear(half))  # noise of the half band
    assert times == pytest.approx([payload * 8 / rate] * 2, rel=1e-9)


def test_tdma_time_share_uses_the_full_band() -> None:
    payload = 5_000_000
    times = _transfer_times(
        {"access": "tdma"}, [Radio("a", BUDGET), Radio("b", BUDGET)], [payload, payload]
    )
    rate = BUDGET.rate_bps(24e6) / 2
    assert times == pytest.approx([payload * 8 / rate] * 2, rel=1e-9)


def test_share_changes_when_a_transfer_leaves() -> None:
    # small and big start together: both at half share until small ends, then big alone
    small, big = 1_000_000, 4_000_000
    times = _transfer_times(
        {"access": "tdma"}, [Radio("a", BUDGET), Radio("b", BUDGET)], [small, big]
    )
    full = BUDGET.rate_bps(24e6)
    t_small = small * 8 / (full / 2)
    assert times[0] == pytest.approx(t_small, rel=1e-9)
    assert times[1] == pytest.approx(t_small + (big - small) * 8 / full, rel=1e-9)


def test_late_arrival_slows_the_first_transfer() -> None:
    payload = 4_000_000
    full = BUDGET.rate_bps(24e6)
    alone = payload * 8 / full
    times = _transfer_times(
        {"access": "tdma"},
        [Radio("a", BUDGET), Radio("b", BUDGET)],
        [payload, payload],
        starts_s=[0.0, alone / 2],
    )
    # a: half done alone, second half at half rate; b: starts at alone/2
    assert times[0] == pytest.approx(alone / 2 + alone, rel=1e-9)


def test_bandwidth_step_changes_the_rate() -> None:
    env = simpy.Environment()
    profile = BandwidthProfile((0.0, 0.1), (10e6, 40e6))
    link = SharedLink(env, profile)
    radio = Radio("a", BUDGET)
    out = {}

    def send():
        record = yield from link.transfer(radio, 5_000_000)
        out["t"] = record.end_s

    env.process(send())
    env.run()
    first = BUDGET.rate_bps(10e6) * 0.1
    rest = 5_000_000 * 8 - first
    assert out["t"] == pytest.approx(0.1 + rest / BUDGET.rate_bps(40e6), rel=1e-9)


def test_block_gains_depend_only_on_stream_and_index() -> None:
    a = BlockFadingGains(NakagamiPowerGain(1, 1), 1e-3, stream(5, "x"))
    b = BlockFadingGains(NakagamiPowerGain(1, 1), 1e-3, stream(5, "x"))
    late = b.gain(5000)
    assert a.gains(0, 6000)[5000] == late
    assert a.block_index(0.002) == 2 and a.block_end_s(0.0025) == pytest.approx(0.003)


def test_named_streams_are_independent_and_stable() -> None:
    x = stream(1, "rep", 0, "ue", 0, "uplink_fading").random(5)
    y = stream(1, "rep", 0, "ue", 1, "uplink_fading").random(5)
    z = stream(1, "rep", 0, "ue", 0, "uplink_fading").random(5)
    assert not np.allclose(x, y)
    np.testing.assert_array_equal(x, z)
    assert not np.allclose(x, stream(2, "rep", 0, "ue", 0, "uplink_fading").random(5))


@pytest.mark.parametrize("access", ["ofdma", "tdma"])
def test_one_radio_gets_one_share_whatever_its_transfer_count(access: str) -> None:
    radio = Radio("a", BUDGET)
    (one,) = _transfer_times({"access": access}, [radio], [2_000_000])
    two = _transfer_times({"access": access}, [radio, radio], [1_000_000, 1_000_000])
    assert two == pytest.approx([one, one], rel=1e-9)


def test_fading_paths_agree_on_a_long_shared_transfer() -> None:
    # one long transfer (vectorised epochs) and short ones (pure-Python epochs) together
    radios = [_fading_radio(1.0, 21 + i) for i in range(3)]
    times = _transfer_times(
        {"access": "ofdma"}, radios, [40_000_000, 200_000, 200_000], starts_s=[0.0, 0.05, 0.3]
    )
    assert all(t > 0 for t in times)
    assert times[0] > 40_000_000 * 8 / BUDGET.rate_bps(24e6)


@pytest.mark.parametrize("access", ["ofdma", "tdma"])
@pytest.mark.parametrize("rate_mode", ["adaptive", "fixed"])
def test_python_and_vectorised_fading_epochs_agree(monkeypatch, access, rate_mode) -> None:
    kwargs = {"access": access, "rate_mode": rate_mode}
    if rate_mode == "fixed":
        kwargs["target_spectral_efficiency"] = 10.0
    payloads = [3_000_000, 200_000, 50_000, 1_000_000]
    starts = [0.0, 0.004, 0.0101, 0.02]

    def times():
        radios = [_fading_radio(1.0, 31 + i) for i in range(len(payloads))]
        done = _transfer_times(kwargs, radios, payloads, starts_s=starts)
        return done, [(r.blocks_served, r.blocks_in_outage) for r in radios]

    fast, fast_blocks = times()
    monkeypatch.setattr(SharedLink, "_fading_step", lambda self, serving, now: None)
    vectorised, vectorised_blocks = times()
    assert fast == pytest.approx(vectorised, rel=1e-9)
    assert fast_blocks == vectorised_blocks
