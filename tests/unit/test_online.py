"""Online Algorithm 1: estimator, oracle switching, and the adaptive policy's lag."""

from __future__ import annotations

import math

import pytest

from gocfdr_des.channel import LinkBudget, Radio
from gocfdr_des.scenario import load_scenario
from gocfdr_des.sim.online import EwmaEstimator, bandwidth_for_rate_hz, run_online

from helpers import SCENARIOS

STEP = SCENARIOS / "examples" / "online_step.yaml"


def test_bandwidth_for_rate_inverts_shannon() -> None:
    budget = LinkBudget(3.5e9, 50.0, 24.0)
    radio = Radio("ue", budget)
    for bandwidth_hz in (1e6, 24e6, 431e6, 5e9):
        assert bandwidth_for_rate_hz(radio, budget.rate_bps(bandwidth_hz)) == pytest.approx(
            bandwidth_hz, rel=1e-8
        )
    assert bandwidth_for_rate_hz(radio, 1e15) == math.inf


def test_ewma() -> None:
    estimator = EwmaEstimator(alpha=0.5)
    estimator.update(10.0)
    estimator.update(20.0)
    assert estimator.value == 15.0


def test_oracle_switches_at_the_steps_and_adaptive_lags() -> None:
    spec = load_scenario(STEP, ["channel.uplink.fading.mode=mean"]).spec
    oracle = run_online(spec, "oracle", 0)
    adaptive = run_online(spec, "adaptive", 0)
    schemes = [(w.time_s, w.scheme) for w in oracle.windows]
    assert oracle.switches == 2
    assert [t for (t, s), (_, prev) in zip(schemes[1:], schemes, strict=False) if s != prev] == [
        20.0,
        40.0,
    ]
    assert adaptive.switches >= 2
    # with the static channel the estimate settles near the true bandwidth
    settled = [w for w in adaptive.windows if 10 <= w.time_s < 20]
    # (a probe that shares the band with the UE's own frame upload reads a little low)
    assert all(w.estimated_bandwidth_hz == pytest.approx(200e6, rel=0.02) for w in settled)
    fixed = run_online(spec, "fixed_local", 0)
    assert fixed.switches == 0
    assert {w.scheme for w in fixed.windows} == {"local_motion"}
