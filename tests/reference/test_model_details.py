"""Model details pinned against their closed forms or documented rules.

Each test names the rule and where it comes from; the expected values are computed here
from that rule, never from the simulator's own output.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
import simpy
from scipy import stats

from gocfdr_des.channel import LinkBudget, shadow_fading_sigma_db
from gocfdr_des.channel.bandwidth_profile import BandwidthProfile
from gocfdr_des.channel.budget import link_budget
from gocfdr_des.channel.shared_link import Radio, SharedLink
from gocfdr_des.compute.cards import hardware_card, local_model_card
from gocfdr_des.compute.inference import Efficiency, InferenceCostModel
from gocfdr_des.results.statistics import quantile_ci, wilson_interval
from gocfdr_des.rng import stream
from gocfdr_des.scenario import load_scenario
from gocfdr_des.sim.gpu_pool import GpuPool
from gocfdr_des.sim.ue import Admission, CameraTiming, UEPipeline
from gocfdr_des.sim.wiring import ue_radio

A100 = hardware_card("a100-80gb-sxm")
UNIT = Efficiency(1.0, 1.0)


# -- language-model inference (compute/inference.py) ---------------------------------------
@pytest.mark.parametrize(("tp", "batch", "prompt"), [(2, 1, 700), (4, 3, 1500), (8, 2, 64)])
def test_prefill_all_reduce_moves_every_prompt_token_of_the_batch(
    tp: int, batch: int, prompt: int
) -> None:
    """Megatron-LM tensor parallelism all-reduces each layer's ``tokens x hidden``
    activations twice; a ring all-reduce of ``S`` bytes costs ``latency + 2 (tp-1)/tp x S /
    link bandwidth`` (Shoeybi et al., 2019, Sec. 3; Patarasuk & Yuan, 2009). Prefill runs
    all ``batch x prompt`` tokens in one step, so its all-reduce term is
    ``2 L (latency + 2 (tp-1)/tp x b P d x bytes / bandwidth)`` on top of the compute- or
    weight-read-bound time (module docstring of ``compute/inference.py``)."""
    card = local_model_card("llama-3.2-11b-vision-instruct")
    model = InferenceCostModel(card, A100, tp=tp, efficiency=UNIT, batch=batch)
    compute_s = model.prefill_flops(prompt) / (tp * A100.peak_flops_for(card.dtype))
    weights_s = card.text_weight_bytes / (tp * A100.memory_bandwidth_bytes_per_s)
    size = batch * prompt * card.hidden_size * card.bytes_per_value
    per_call = A100.interconnect_latency_s + 2 * (tp - 1) / tp * size / (
        A100.interconnect_bytes_per_s
    )
    expected = max(compute_s, weights_s) + 2 * card.layers * per_call
    assert model.prefill_s(prompt) == pytest.approx(expected, rel=1e-12)


def test_prefill_on_one_gpu_has_no_all_reduce() -> None:
    """With ``tp = 1`` there is no collective: TTFT is the roofline bound alone."""
    card = local_model_card("llama-3.2-3b-instruct")
    model = InferenceCostModel(card, A100, tp=1, efficiency=UNIT, batch=2)
    compute_s = model.prefill_flops(900) / A100.peak_flops_for(card.dtype)
    weights_s = card.text_weight_bytes / A100.memory_bandwidth_bytes_per_s
    assert model.prefill_s(900) == pytest.approx(max(compute_s, weights_s), rel=1e-12)


@pytest.mark.parametrize(
    ("prompt", "output", "image"), [(500, 200, 0), (3000, 1, 0), (64, 900, 1601)]
)
def test_tpot_is_the_mean_step_over_a_context_growing_from_prompt_to_prompt_plus_output(
    prompt: int, output: int, image: int
) -> None:
    """Documented rule (``InferenceCostModel.timing``): the context grows linearly from
    ``P`` to ``P + O`` over the generation and TPOT is the mean decode step. A memory-bound
    step is affine in the context (``(W + c x kv) / bandwidth``), and the mean of an affine
    function over ``[P, P + O]`` is the mean of its end values: ``TPOT = (step(P) +
    step(P + O)) / 2 = step(P + O/2)``, not the step at the prompt or at the final
    context."""
    card = local_model_card("llama-3.2-11b-vision-instruct")
    model = InferenceCostModel(card, A100, tp=1, efficiency=Efficiency(0.6, 0.8))
    bandwidth = A100.memory_bandwidth_bytes_per_s * 0.8

    def step(context: float) -> float:  # the decode closed form, memory-bound at batch 1
        cross = image * card.cross_kv_bytes_per_vision_token
        return (card.text_weight_bytes + context * card.kv_bytes_per_token + cross) / bandwidth

    timing = model.timing(prompt, output, image)
    assert timing.tpot_s == pytest.approx((step(prompt) + step(prompt + output)) / 2, rel=1e-12)
    assert timing.total_s - timing.ttft_s == pytest.approx(
        output * step(prompt + output / 2), rel=1e-12
    )


# -- camera (sim/ue.py, scenario camera.jitter) --------------------------------------------
def _captures(jitter_s: float, period_s: float, count: int) -> list[tuple[int, float]]:
    env = simpy.Environment()
    budget = LinkBudget(3.5e9, 50.0, 24.0)
    pipeline = UEPipeline(
        env,
        0,
        [],
        link=SharedLink(env, BandwidthProfile.constant(1e8)),
        radio=Radio("ue0", budget),
        edge=GpuPool(env, 1),
        camera=CameraTiming(period_s, 0.0, jitter_s),
        admission=Admission(),
        faults=[],
        cost_rng=np.random.default_rng(1),
        camera_rng=stream(7, "camera-jitter-test"),
    )
    stop_s = (count - 0.5) * period_s
    env.process(pipeline.run_camera(stop_s))
    env.run()
    return [(frame.index, frame.capture_s) for frame in pipeline.frames]


def test_camera_jitter_only_delays_a_capture_by_a_half_normal_of_scale_jitter() -> None:
    """Documented rule (``camera.jitter`` in ``scenario/schema.py``, ``sim/ue.py``): frame
    ``k`` is captured at ``k / fps + phase + |N(0, jitter)|``: never before its tick, each
    delay independent (it does not accumulate), half-normal with scale ``jitter``, so
    ``E[d^2] = jitter^2`` and ``E[d] = jitter sqrt(2/pi)`` (Johnson, Kotz & Balakrishnan,
    *Continuous Univariate Distributions* 1, 2nd ed., Sec. 13.10)."""
    period, jitter, count = 0.1, 0.004, 4000
    captures = _captures(jitter, period, count)
    assert [index for index, _ in captures] == list(range(count))
    delays = np.array([capture - index * period for index, capture in captures])
    assert delays.min() >= 0.0  # never early
    assert delays.max() < period / 2  # each delay is drawn afresh around its own tick
    # a seeded sample of 4000: the moments lie within a few standard errors (~2 %)
    assert math.sqrt(float(np.mean(delays**2))) == pytest.approx(jitter, rel=0.08)
    assert float(np.mean(delays)) == pytest.approx(jitter * math.sqrt(2 / math.pi), rel=0.08)


def test_camera_without_jitter_captures_exactly_on_its_ticks() -> None:
    """``jitter = 0``: frame ``k`` at ``k x period`` exactly (no draw at all)."""
    assert _captures(0.0, 0.25, 5) == [(k, k * 0.25) for k in range(5)]


# -- shadowing (sim/wiring.py ue_radio, channel/shared_link.py Radio) -----------------------
@pytest.mark.parametrize("ue", [0, 1, 2, 3])
def test_a_shadowing_draw_adds_to_the_path_loss_and_lowers_the_snr(table2_path, ue: int) -> None:
    """Log-normal shadowing is a zero-mean Gaussian ``X ~ N(0, sigma_SF)`` in dB added to
    the path loss (3GPP TR 38.901 Sec. 7.4.1, Table 7.4.1-1 gives sigma_SF), so the SNR
    drops by ``X`` dB. UE ``u``'s draw in replication ``r`` comes from the named stream
    ``rep r / ue u / shadowing`` (``ue_radio``); the radio's SNR in 1 Hz without fading is
    then ``SNR_budget(1 Hz) x 10^(-X/10)``."""
    spec = load_scenario(table2_path, ["channel.uplink.shadowing=true"]).points[0].spec
    link = spec.channel.uplink
    budget = LinkBudget(
        link.carrier_hz, link.distance_m, link.tx_power_dbm, path_loss_model=link.path_loss
    )
    replication = 3
    sigma = shadow_fading_sigma_db(link.path_loss)
    draw_db = stream(spec.seed, "rep", replication, "ue", ue, "shadowing").normal(0.0, sigma)
    radio = ue_radio(link, budget, spec, ue, replication)
    # Radio.snr_1hz_linear leaves out the mean fading gain (the gains multiply it later)
    snr_db = 10 * math.log10(radio.snr_1hz_linear * budget.fading.mean)
    assert snr_db - 10 * math.log10(budget.snr_linear(1.0)) == pytest.approx(-draw_db, abs=1e-9)


def test_radio_shadowing_db_is_a_gain_on_the_snr() -> None:
    """``Radio.shadowing_db`` is the shadowing's effect on the received power in dB
    (the negated path-loss draw): ``+3 dB`` doubles the SNR."""
    budget = LinkBudget(3.5e9, 50.0, 24.0)
    plain, raised = Radio("a", budget), Radio("b", budget, shadowing_db=10 * math.log10(2))
    assert raised.snr_1hz_linear == pytest.approx(2 * plain.snr_1hz_linear, rel=1e-12)


# -- order-statistic quantile interval (results/statistics.py) ------------------------------
def _exact_ranks(n: int, q: Fraction, tail: Fraction) -> tuple[int | None, int | None]:
    """The documented ranks in exact arithmetic: ``l`` the largest with ``P(B < l) <=
    tail``, ``u`` the smallest with ``P(B >= u) <= tail``, ``B ~ Binomial(n, q)``."""
    pmf = [math.comb(n, j) * q**j * (1 - q) ** (n - j) for j in range(n + 1)]
    lows = [r for r in range(1, n + 1) if sum(pmf[:r]) <= tail]
    highs = [r for r in range(1, n + 1) if sum(pmf[r:]) <= tail]
    return (lows[-1] if lows else None), (highs[0] if highs else None)


@pytest.mark.parametrize(
    ("n", "q", "tail"),
    [
        (3, Fraction(1, 2), Fraction(1, 8)),  # P(B < 1) = P(B >= 3) = 1/8 exactly
        (4, Fraction(1, 2), Fraction(1, 16)),
        (6, Fraction(1, 2), Fraction(7, 64)),  # P(B <= 1) = 7/64
        (4, Fraction(1, 4), Fraction(81, 256)),  # P(B = 0) = (3/4)^4: scipy rounds it up
        (10, Fraction(1, 4), Fraction(3, 4) ** 10),
    ],
)
def test_quantile_ranks_include_a_binomial_tail_that_lands_exactly_on_alpha_over_2(
    n: int, q: Fraction, tail: Fraction
) -> None:
    """Distribution-free quantile interval ``[x_(l), x_(u)]`` (David & Nagaraja, *Order
    Statistics*, 2003, Sec. 7.1; Hahn & Meeker, 1991, Sec. 5.2) with the documented
    equal-tailed ranks ``P(B < l) <= alpha/2`` and ``P(B >= u) <= alpha/2``: a tail equal
    to ``alpha/2`` is admitted (coverage ``P(l <= B < u) >= c`` still holds, with
    equality), also when the floating-point CDF rounds a hair above ``alpha/2``."""
    confidence = float(1 - 2 * tail)
    assert Fraction(0.5 * (1.0 - confidence)) == tail  # the tie is exact in floating point
    low, high = _exact_ranks(n, q, tail)
    assert low is not None and high is not None
    values = np.arange(1.0, n + 1.0)  # x_(r) = r
    ci = quantile_ci(values, float(q), confidence)
    assert (ci.low, ci.high) == (float(low), float(high))


@pytest.mark.parametrize("trials", [1, 3, 10, 40, 113])
def test_wilson_interval_at_all_successes_and_none_is_closed(trials: int) -> None:
    """Wilson (1927) score interval at the edges (``statistics.py`` module docstring): at
    ``p = 1`` the formula gives ``[n / (n + z^2), 1]`` and at ``p = 0`` ``[0, z^2 / (n +
    z^2)]`` exactly (the square root reduces to ``z / (2n)``); the upper end at ``k = n``
    is exactly 1, not a rounding of it, and ``low(k) = 1 - high(n - k)`` (symmetry)."""
    z2 = float(stats.norm.ppf(0.975)) ** 2
    every, none = wilson_interval(trials, trials), wilson_interval(0, trials)
    assert every.high == 1.0 and none.low == 0.0
    assert every.low == pytest.approx(trials / (trials + z2), rel=1e-12)
    assert none.high == pytest.approx(z2 / (trials + z2), rel=1e-12)
    for k in range(trials + 1):
        assert wilson_interval(k, trials).low == pytest.approx(
            1.0 - wilson_interval(trials - k, trials).high, abs=1e-12
        )


# -- link budget from the scenario (channel/budget.py) -------------------------------------
def test_scenario_fading_m_is_the_nakagami_shape_and_omega_its_mean(table2_path) -> None:
    """Nakagami-m power gain (paper Sec. III-D): ``g ~ Gamma(shape m, scale Omega / m)``,
    mean ``Omega``, variance ``Omega^2 / m`` (Nakagami, 1960). A scenario's ``fading.m``
    and ``fading.omega`` reach the link budget in those roles: the mean SNR scales by
    ``Omega`` and the gain's variance is ``Omega^2 / m``."""
    overrides = ["channel.uplink.fading.m=2.5", "channel.uplink.fading.omega=0.7"]
    link = load_scenario(table2_path, overrides).points[0].spec.channel.uplink
    fading = link_budget(link).fading
    assert (fading.mean, fading.variance) == pytest.approx((0.7, 0.7**2 / 2.5), rel=1e-12)
    rayleigh = link.fading.model_copy(update={"m": 1.0, "omega": 1.0})
    unit = link.model_copy(update={"fading": rayleigh})
    ratio = link_budget(link).snr_linear(1e6) / link_budget(unit).snr_linear(1e6)
    assert ratio == pytest.approx(0.7, rel=1e-12)
