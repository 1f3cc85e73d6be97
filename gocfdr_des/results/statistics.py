"""Summary statistics for replicated simulation output (no simulation code here).

Formulas
--------
Mean (``mean_ci``): the Student t interval ``xbar +/- t_{(1+c)/2, n-1} * s / sqrt(n)`` with
``s`` the sample std (``ddof=1``).

Quantile (``quantile_ci``): the distribution-free order-statistic interval
``[x_(l), x_(u)]`` (1-based ranks of the sorted sample). If ``xi_q`` is the true
``q``-quantile of a continuous distribution, the number ``B`` of observations below it is
``Binomial(n, q)`` and ``P(x_(l) <= xi_q < x_(u)) = P(l <= B < u)`` (David & Nagaraja,
*Order Statistics*, 3rd ed., 2003, Sec. 7.1; Hahn & Meeker, *Statistical Intervals*, 1991,
Sec. 5.2). The ranks are equal-tailed: ``l`` is the largest rank with
``P(B < l) <= alpha/2`` and ``u`` the smallest with ``P(B >= u) <= alpha/2``
(``alpha = 1 - c``), so the coverage ``P(l <= B < u)`` is at least ``c``. A tail equal to
``alpha/2`` is admitted; since the binomial CDF is computed in floating point, a tail within
a relative ``1e-10`` of ``alpha/2`` counts as equal (an exact tie such as
``P(B = 0) = (3/4)^4`` would otherwise round either way). The point estimate is
``numpy.quantile(values, q)`` (linear interpolation).

Proportion (``wilson_interval``): the Wilson (1927) score interval, with
``z = Phi^{-1}((1+c)/2)`` and ``p = k/n``::

    (p + z^2/(2n) +/- z * sqrt(p(1-p)/n + z^2/(4n^2))) / (1 + z^2/n)

(E. B. Wilson, "Probable inference, the law of succession, and statistical inference",
JASA 22, 1927; Newcombe, Statistics in Medicine 17, 1998, method 3).

Degenerate cases
----------------
* ``mean_ci`` with ``n == 1``: ``std`` is ``nan`` and the half-width is ``+inf``, so the
  interval is ``(-inf, +inf)``: one replication says nothing about the spread, and an
  infinite half-width fails every precision target (see ``precision_reached``).
* ``quantile_ci`` when ``n`` is too small for a rank to exist on one side (``(1-q)^n >
  alpha/2`` for the lower side, ``q^n > alpha/2`` for the upper): that bound is ``nan``
  ("cannot be bounded at this confidence"), not the sample min/max, which would
  understate the uncertainty. The other side keeps its rank from the rule above.

All functions take a 1-D sequence of finite numbers; ``nan`` or ``inf`` values raise
``ValueError`` (a replication that never finished should be dropped or counted, explicitly,
before summarising).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats

__all__ = [
    "MeanCI",
    "Proportion",
    "QuantileCI",
    "mean_ci",
    "precision_reached",
    "quantile_ci",
    "quantile_key",
    "student_t_quantile",
    "summarize",
    "wilson_interval",
]


@dataclass(frozen=True)
class MeanCI:
    """Sample mean with its Student t confidence interval ``[low, high]``."""

    n: int
    mean: float
    std: float
    half_width: float
    low: float
    high: float


@dataclass(frozen=True)
class QuantileCI:
    """A ``q``-quantile estimate with its order-statistic interval (``nan``: unbounded side)."""

    q: float
    estimate: float
    low: float
    high: float


@dataclass(frozen=True)
class Proportion:
    """``successes`` of ``trials`` with the Wilson score interval ``[low, high]``."""

    successes: int
    trials: int
    p: float
    low: float
    high: float


def _check_confidence(confidence: float) -> float:
    c = float(confidence)
    if not 0.0 < c < 1.0:
        raise ValueError(f"confidence={confidence!r} must be strictly between 0 and 1")
    return c


def _as_values(values: ArrayLike, *, allow_empty: bool = False) -> np.ndarray:
    try:
        x = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"values must be a sequence of numbers ({exc})") from None
    if x.ndim != 1:
        raise ValueError(f"values must be 1-D, got shape {x.shape}")
    if x.size == 0 and not allow_empty:
        raise ValueError("values is empty; need at least one value")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"values[{i}]={float(x[i])!r} must be finite ({bad.size} non-finite value(s))"
        )
    return x


@functools.cache
def student_t_quantile(probability: float, dof: int) -> float:
    """Student t quantile ``t_{probability, dof}`` (scipy's), kept per argument pair: a
    results table asks for the same few in every group."""
    return float(stats.t.ppf(probability, dof))


@functools.cache
def _normal_quantile(probability: float) -> float:
    return float(stats.norm.ppf(probability))


def _t_half_width(std: float, n: int, confidence: float) -> float:
    if n < 2:
        return math.inf
    return student_t_quantile(0.5 * (1.0 + confidence), n - 1) * std / math.sqrt(n)


def mean_ci_columns(values: ArrayLike, metric: str, confidence: float = 0.95) -> dict[str, float]:
    """``{metric}_mean_s`` and its Student t interval ``{metric}_ci_low_s`` /
    ``{metric}_ci_high_s`` (:func:`mean_ci`), the columns of the summary tables."""
    ci = mean_ci(values, confidence)
    return {
        f"{metric}_mean_s": ci.mean,
        f"{metric}_ci_low_s": ci.low,
        f"{metric}_ci_high_s": ci.high,
    }


def mean_ci(values: ArrayLike, confidence: float = 0.95) -> MeanCI:
    """Mean and Student t interval ``mean +/- t_{(1+c)/2, n-1} * s / sqrt(n)``.

    ``n == 1`` gives ``std = nan``, ``half_width = inf`` and ``(low, high) = (-inf, inf)``;
    ``n == 0`` raises ``ValueError``.
    """
    c = _check_confidence(confidence)
    x = _as_values(values)
    n = int(x.size)
    mean = float(np.mean(x))
    std = float(np.std(x, ddof=1)) if n >= 2 else math.nan
    half = _t_half_width(std, n, c)
    return MeanCI(n=n, mean=mean, std=std, half_width=half, low=mean - half, high=mean + half)


_TIE_REL = 1e-10
"""Relative tolerance within which a binomial tail counts as equal to ``alpha/2``."""


@functools.lru_cache(maxsize=4096)
def _order_statistic_ranks(n: int, q: float, confidence: float) -> tuple[int | None, int | None]:
    """1-based ranks ``(l, u)`` of the equal-tailed interval; ``None`` where none exists.

    A pure function of its arguments, cached: the groups of a sweep table mostly share ``n``,
    and each call evaluates two binomial tails over ``n`` ranks.
    """
    # a tail within rounding of alpha/2 counts as equal to it (module docstring)
    tail = 0.5 * (1.0 - confidence) * (1.0 + _TIE_REL)
    ranks = np.arange(1, n + 1)
    below = stats.binom.cdf(ranks - 1, n, q)  # P(B < r) = P(B <= r - 1)
    at_or_above = stats.binom.sf(ranks - 1, n, q)  # P(B >= r)
    lower_ok = np.flatnonzero(below <= tail)
    upper_ok = np.flatnonzero(at_or_above <= tail)
    low_rank = int(ranks[lower_ok[-1]]) if lower_ok.size else None
    high_rank = int(ranks[upper_ok[0]]) if upper_ok.size else None
    return low_rank, high_rank


def quantile_ci(values: ArrayLike, q: float, confidence: float = 0.95) -> QuantileCI:
    """``q``-quantile (numpy, linear) with a distribution-free order-statistic interval.

    A side that cannot be bounded at this ``confidence`` and ``n`` is ``nan`` (module
    docstring). ``q`` must be strictly between 0 and 1.
    """
    c = _check_confidence(confidence)
    return _quantile_ci_of_sorted(np.sort(_as_values(values)), _check_quantile(q), c)


def _check_quantile(q: float) -> float:
    qf = float(q)
    if not 0.0 < qf < 1.0:
        raise ValueError(f"q={q!r} must be strictly between 0 and 1")
    return qf


def _quantile_ci_of_sorted(x: np.ndarray, qf: float, c: float) -> QuantileCI:
    """:func:`quantile_ci` of checked, ascending ``x``."""
    estimate = float(np.quantile(x, qf, method="linear"))
    low_rank, high_rank = _order_statistic_ranks(int(x.size), qf, c)
    low = float(x[low_rank - 1]) if low_rank is not None else math.nan
    high = float(x[high_rank - 1]) if high_rank is not None else math.nan
    return QuantileCI(q=qf, estimate=estimate, low=low, high=high)


def _as_count(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ValueError(f"{name}={value!r} must be an integer count")
    return int(value)


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> Proportion:
    """Proportion ``successes / trials`` with the Wilson score interval (module docstring).

    Needs ``trials >= 1`` and ``0 <= successes <= trials``. The interval is exactly
    ``[0, ...]`` at ``successes == 0`` and ``[..., 1]`` at ``successes == trials``.
    """
    c = _check_confidence(confidence)
    k = _as_count("successes", successes)
    n = _as_count("trials", trials)
    if n < 1:
        raise ValueError(f"trials={n!r} must be >= 1")
    if not 0 <= k <= n:
        raise ValueError(f"successes={k!r} must be between 0 and trials={n!r}")
    z = _normal_quantile(0.5 * (1.0 + c))
    p = k / n
    z2_n = z * z / n
    denom = 1.0 + z2_n
    centre = (p + 0.5 * z2_n) / denom
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denom
    low = 0.0 if k == 0 else max(0.0, centre - half)
    high = 1.0 if k == n else min(1.0, centre + half)
    return Proportion(successes=k, trials=n, p=p, low=low, high=high)


def quantile_key(q: float) -> str:
    """Column name of a quantile: ``f"p{q*100:g}"`` (``0.5 -> "p50"``, ``0.995 -> "p99.5"``)."""
    return f"p{float(q) * 100:g}"


def summarize(
    values_s: ArrayLike,
    *,
    deadline_s: float = 0.2,
    quantiles: Sequence[float] = (0.5, 0.9, 0.95, 0.99),
    confidence: float = 0.95,
) -> dict[str, float]:
    """Flat summary of replicated latencies in seconds, for a results table.

    Keys, in order: ``n``, ``mean``, ``std``, ``mean_ci_low``, ``mean_ci_high``; for each
    ``q`` in ``quantiles`` (named by :func:`quantile_key`, e.g. ``p50``) the estimate and
    ``<name>_ci_low``, ``<name>_ci_high``; then ``deadline_miss_p``,
    ``deadline_miss_ci_low``, ``deadline_miss_ci_high`` (a miss is ``value > deadline_s``,
    Wilson interval) and ``deadline_s``. ``n`` is an ``int``; the rest are floats, with the
    ``nan``/``inf`` conventions of :func:`mean_ci` and :func:`quantile_ci`.
    """
    deadline = float(deadline_s)
    if math.isnan(deadline):
        raise ValueError(f"deadline_s={deadline_s!r} must be a number, not nan")
    c = _check_confidence(confidence)
    x = _as_values(values_s)
    names = [quantile_key(q) for q in quantiles]
    if len(set(names)) != len(names):
        raise ValueError(f"quantiles={tuple(quantiles)!r} give duplicate names {names!r}")

    m = mean_ci(x, c)
    out: dict[str, float] = {
        "n": m.n,
        "mean": m.mean,
        "std": m.std,
        "mean_ci_low": m.low,
        "mean_ci_high": m.high,
    }
    ordered = np.sort(x)
    for name, q in zip(names, quantiles, strict=True):
        qc = _quantile_ci_of_sorted(ordered, _check_quantile(q), c)
        out[name] = qc.estimate
        out[f"{name}_ci_low"] = qc.low
        out[f"{name}_ci_high"] = qc.high
    miss = wilson_interval(int(np.count_nonzero(x > deadline)), int(x.size), c)
    out["deadline_miss_p"] = miss.p
    out["deadline_miss_ci_low"] = miss.low
    out["deadline_miss_ci_high"] = miss.high
    out["deadline_s"] = deadline
    return out


def _check_target(name: str, value: float | None) -> float | None:
    if value is None:
        return None
    target = float(value)
    if not (math.isfinite(target) and target > 0):
        raise ValueError(f"{name}={value!r} must be a finite number > 0")
    return target


def precision_reached(
    values: ArrayLike,
    *,
    rel_half_width: float | None = None,
    abs_half_width: float | None = None,
    confidence: float = 0.95,
    min_n: int = 10,
) -> bool:
    """Whether the t-interval of the mean is narrow enough to stop replicating.

    True when ``n >= min_n`` and the half-width ``h`` of :func:`mean_ci` meets every target
    given: ``h <= rel_half_width * |mean|`` and/or ``h <= abs_half_width``. At least one
    target is required; ``min_n`` must be ``>= 2`` (a t-interval needs two values). Fewer
    than ``min_n`` values (including none) give False rather than an error, so this can
    drive a sequential stopping loop from the first replication.
    """
    rel = _check_target("rel_half_width", rel_half_width)
    absolute = _check_target("abs_half_width", abs_half_width)
    if rel is None and absolute is None:
        raise ValueError(
            "rel_half_width=None and abs_half_width=None: give at least one precision target"
        )
    min_count = _as_count("min_n", min_n)
    if min_count < 2:
        raise ValueError(f"min_n={min_n!r} must be >= 2 (a t-interval needs two values)")
    c = _check_confidence(confidence)
    x = _as_values(values, allow_empty=True)
    if x.size < min_count:
        return False
    m = mean_ci(x, c)
    rel_ok = rel is None or m.half_width <= rel * abs(m.mean)
    abs_ok = absolute is None or m.half_width <= absolute
    return rel_ok and abs_ok
