"""Summary statistics: published values, scipy references and a seeded coverage check."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from gocfdr_des.results.statistics import (
    MeanCI,
    mean_ci,
    precision_reached,
    quantile_ci,
    quantile_key,
    summarize,
    wilson_interval,
)

# --- mean_ci -----------------------------------------------------------------------------


@pytest.mark.parametrize("confidence", [0.9, 0.95, 0.99])
@pytest.mark.parametrize("n", [2, 5, 30])
def test_mean_ci_matches_scipy_t_interval(n: int, confidence: float) -> None:
    values = np.random.default_rng(n).lognormal(-3.5, 0.4, size=n)
    ci = mean_ci(values, confidence)
    sem = values.std(ddof=1) / math.sqrt(n)
    low, high = stats.t.interval(confidence, n - 1, loc=values.mean(), scale=sem)
    assert ci.n == n
    assert ci.mean == pytest.approx(values.mean())
    assert ci.std == pytest.approx(values.std(ddof=1))
    assert ci.low == pytest.approx(low, rel=1e-12)
    assert ci.high == pytest.approx(high, rel=1e-12)
    assert ci.half_width == pytest.approx((high - low) / 2.0, rel=1e-12)


def test_mean_ci_textbook_value() -> None:
    # mean 2, s = 1, n = 3: t_{0.975, 2} = 4.302653 (standard t table)
    ci = mean_ci([1.0, 2.0, 3.0])
    assert ci.half_width == pytest.approx(4.302653 / math.sqrt(3.0), rel=1e-6)


def test_mean_ci_single_value_is_unbounded() -> None:
    ci = mean_ci([0.031])
    assert ci.n == 1
    assert ci.mean == 0.031
    assert math.isnan(ci.std)
    assert ci.half_width == math.inf
    assert (ci.low, ci.high) == (-math.inf, math.inf)


def test_mean_ci_constant_values() -> None:
    assert mean_ci([0.2] * 5) == MeanCI(n=5, mean=0.2, std=0.0, half_width=0.0, low=0.2, high=0.2)


@pytest.mark.parametrize(
    ("values", "confidence", "message"),
    [
        ([], 0.95, r"values is empty"),
        ([0.1, math.nan], 0.95, r"values\[1\]=nan must be finite"),
        ([0.1, math.inf], 0.95, r"values\[1\]=inf must be finite"),
        ([[0.1, 0.2]], 0.95, r"values must be 1-D"),
        ([0.1, 0.2], 1.0, r"confidence=1.0 must be strictly between 0 and 1"),
        ([0.1, 0.2], 0.0, r"confidence=0.0 must be strictly between 0 and 1"),
    ],
)
def test_mean_ci_rejects(values: list, confidence: float, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        mean_ci(values, confidence)


# --- quantile_ci -------------------------------------------------------------------------


def test_median_ci_published_ranks() -> None:
    # 95% distribution-free median intervals (e.g. Conover, Practical Nonparametric
    # Statistics, Table A3): n = 10 -> (x_(2), x_(9)); n = 20 -> (x_(6), x_(15)).
    ci10 = quantile_ci(np.arange(1.0, 11.0), 0.5)
    assert (ci10.low, ci10.high) == (2.0, 9.0)
    assert ci10.estimate == 5.5
    ci20 = quantile_ci(np.arange(20.0, 0.0, -1.0), 0.5)  # order of input is irrelevant
    assert (ci20.low, ci20.high) == (6.0, 15.0)
    assert ci20.q == 0.5


def test_quantile_ci_coverage_meets_the_binomial_bound() -> None:
    n, q, confidence = 50, 0.9, 0.95
    values = np.arange(1.0, n + 1.0)  # value == rank
    ci = quantile_ci(values, q, confidence)
    low_rank, high_rank = int(ci.low), int(ci.high)
    coverage = stats.binom.cdf(high_rank - 1, n, q) - stats.binom.cdf(low_rank - 1, n, q)
    assert coverage >= confidence
    # equal tails: neither rank can move inward without a tail exceeding alpha / 2
    assert stats.binom.cdf(low_rank, n, q) > 0.025  # P(B < l + 1)
    assert stats.binom.sf(high_rank - 2, n, q) > 0.025  # P(B >= u - 1)


def test_quantile_ci_unbounded_sides_are_nan() -> None:
    # n = 5: (1/2)^5 = 0.031 > 0.025, so no 95% bound on either side of the median
    ci = quantile_ci([0.1, 0.2, 0.3, 0.4, 0.5], 0.5)
    assert ci.estimate == 0.3
    assert math.isnan(ci.low)
    assert math.isnan(ci.high)
    # n = 20, q = 0.9: 0.9^20 = 0.12 > 0.025, so the upper side is unbounded, lower is not
    ci = quantile_ci(np.arange(1.0, 21.0), 0.9)
    assert ci.low == 15.0
    assert math.isnan(ci.high)
    assert ci.estimate == pytest.approx(np.quantile(np.arange(1.0, 21.0), 0.9))


def test_median_ci_seeded_coverage() -> None:
    rng = np.random.default_rng(20240607)
    true_median = math.log(2.0)  # of Exponential(1)
    reps = 2000
    covered = 0
    for _ in range(reps):
        ci = quantile_ci(rng.exponential(1.0, size=200), 0.5)
        covered += ci.low <= true_median <= ci.high
    assert 0.93 <= covered / reps <= 0.975


@pytest.mark.parametrize("q", [0.0, 1.0, -0.1, math.nan])
def test_quantile_ci_rejects_q(q: float) -> None:
    with pytest.raises(ValueError, match=r"q=.* must be strictly between 0 and 1"):
        quantile_ci([0.1, 0.2, 0.3], q)


# --- wilson_interval ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("successes", "trials", "low", "high"),
    [
        (0, 10, 0.0, 0.2775),
        (5, 10, 0.2366, 0.7634),
        # Newcombe (1998), Statistics in Medicine 17:857-872, Table I, method 3
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
        (29, 29, 0.8830, 1.0),
    ],
)
def test_wilson_published_values(successes: int, trials: int, low: float, high: float) -> None:
    result = wilson_interval(successes, trials)
    assert result.successes == successes
    assert result.trials == trials
    assert result.p == successes / trials
    assert result.low == pytest.approx(low, abs=5e-5)
    assert result.high == pytest.approx(high, abs=5e-5)


def test_wilson_zero_successes_closed_form() -> None:
    z = stats.norm.ppf(0.995)
    result = wilson_interval(0, 40, confidence=0.99)
    assert result.low == 0.0
    assert result.high == pytest.approx(z * z / (40 + z * z), rel=1e-12)


@pytest.mark.parametrize(
    ("successes", "trials", "message"),
    [
        (1, 0, r"trials=0 must be >= 1"),
        (-1, 10, r"successes=-1 must be between 0 and trials=10"),
        (11, 10, r"successes=11 must be between 0 and trials=10"),
        (2.5, 10, r"successes=2.5 must be an integer count"),
        (True, 10, r"successes=True must be an integer count"),
    ],
)
def test_wilson_rejects(successes: object, trials: int, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        wilson_interval(successes, trials)  # type: ignore[arg-type]


# --- summarize ---------------------------------------------------------------------------


def test_summarize_keys_and_values() -> None:
    values = np.random.default_rng(3).exponential(0.1, size=500)
    out = summarize(values, deadline_s=0.25)
    expected_keys = ["n", "mean", "std", "mean_ci_low", "mean_ci_high"]
    for name in ("p50", "p90", "p95", "p99"):
        expected_keys += [name, f"{name}_ci_low", f"{name}_ci_high"]
    expected_keys += ["deadline_miss_p", "deadline_miss_ci_low", "deadline_miss_ci_high"]
    expected_keys += ["deadline_s"]
    assert list(out) == expected_keys
    assert out["n"] == 500
    ci = mean_ci(values)
    assert (out["mean"], out["mean_ci_low"], out["mean_ci_high"]) == (ci.mean, ci.low, ci.high)
    q90 = quantile_ci(values, 0.9)
    assert (out["p90"], out["p90_ci_low"], out["p90_ci_high"]) == (q90.estimate, q90.low, q90.high)
    misses = int(np.sum(values > 0.25))
    miss = wilson_interval(misses, 500)
    assert out["deadline_miss_p"] == misses / 500
    assert (out["deadline_miss_ci_low"], out["deadline_miss_ci_high"]) == (miss.low, miss.high)
    assert out["deadline_s"] == 0.25


def test_summarize_fractional_percentile_names() -> None:
    out = summarize(np.linspace(0.0, 1.0, 1001), quantiles=(0.995, 0.07, 0.29))
    assert {"p99.5", "p99.5_ci_low", "p99.5_ci_high", "p7", "p29"} <= set(out)
    assert out["p99.5"] == pytest.approx(0.995)
    assert quantile_key(0.5) == "p50"
    assert quantile_key(0.999) == "p99.9"


def test_summarize_miss_is_strictly_greater() -> None:
    out = summarize([0.1, 0.2, 0.2, 0.3], deadline_s=0.2)
    assert out["deadline_miss_p"] == 0.25


def test_summarize_rejects_duplicate_quantile_names() -> None:
    with pytest.raises(ValueError, match=r"duplicate names"):
        summarize([0.1, 0.2], quantiles=(0.5, 0.5))


# --- precision_reached -------------------------------------------------------------------


def test_precision_reached_relative_and_absolute() -> None:
    values = np.random.default_rng(11).normal(1.0, 0.1, size=100)
    half = mean_ci(values).half_width  # about 0.02
    rel = half / abs(values.mean())
    assert precision_reached(values, rel_half_width=rel * 1.01)
    assert not precision_reached(values, rel_half_width=rel * 0.99)
    assert precision_reached(values, abs_half_width=half * 1.01)
    assert not precision_reached(values, abs_half_width=half * 0.99)
    # every given target must hold
    assert not precision_reached(values, rel_half_width=rel * 1.01, abs_half_width=half * 0.99)
    assert precision_reached(values, rel_half_width=rel * 1.01, abs_half_width=half * 1.01)


def test_precision_reached_needs_min_n() -> None:
    values = [1.0, 1.0001, 0.9999, 1.0]
    assert not precision_reached(values, rel_half_width=0.5)  # min_n = 10
    assert precision_reached(values, rel_half_width=0.5, min_n=4)
    assert not precision_reached([], abs_half_width=1.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({}, r"give at least one precision target"),
        ({"rel_half_width": 0.0}, r"rel_half_width=0.0 must be a finite number > 0"),
        ({"abs_half_width": -1.0}, r"abs_half_width=-1.0 must be a finite number > 0"),
        ({"abs_half_width": 1.0, "min_n": 1}, r"min_n=1 must be >= 2"),
    ],
)
def test_precision_reached_rejects(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        precision_reached([1.0, 2.0, 3.0], **kwargs)
