"""Two co-simulation episode tables as statistical populations, point by point.

Per point (a row group of ``point``): the counts of ``success``, ``detected`` and
``collision`` by a two-sided Fisher exact test, and the means of ``fdr_s`` and
``detection_s`` (over the episodes where they are finite) by Welch's unequal-variance
t-test. All p-values of the comparison are adjusted together by Holm's step-down method,
so ``alpha`` bounds the chance that two tables drawn from the same population are called
different (the family-wise error rate), however many points a study has.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import stats

COUNT_COLUMNS = ("success", "detected", "collision")
MEAN_COLUMNS = ("fdr_s", "detection_s")


@dataclass(frozen=True)
class Test:
    """One test of one point: what was compared, both sides, and its raw p-value."""

    point: int
    column: str
    committed: str
    fresh: str
    p_value: float


@dataclass
class EpisodeComparison:
    """Every test, and which of them Holm's method rejects at ``alpha``."""

    alpha: float
    tests: list[Test] = field(default_factory=list)
    rejected: list[Test] = field(default_factory=list)
    same_outcomes: int = 0
    episodes: int = 0
    unmatched_points: list[int] = field(default_factory=list)

    @property
    def reproduced(self) -> bool:
        return not self.rejected and not self.unmatched_points and self.tests != []

    def lines(self) -> list[str]:
        head = (
            f"{len(self.tests)} tests over {self.episodes} episode pairs "
            f"({self.same_outcomes} with the same outcome), Holm at {self.alpha:g}: "
            f"{len(self.rejected)} rejected"
        )
        shown = [
            f"point {t.point} {t.column}: {t.committed} against {t.fresh} (p = {t.p_value:.2g})"
            for t in self.rejected[:4]
        ]
        if self.unmatched_points:
            shown.append(f"points in one table only: {self.unmatched_points[:8]}")
        return [head, *shown]


def holm_rejections(p_values: list[float], alpha: float) -> list[bool]:
    """Holm's step-down procedure: which hypotheses are rejected at family-wise ``alpha``."""
    order = np.argsort(p_values, kind="stable")
    rejected = [False] * len(p_values)
    for rank, index in enumerate(order):
        if p_values[index] > alpha / (len(p_values) - rank):
            break
        rejected[index] = True
    return rejected


def _count_test(point: int, column: str, a: pd.Series, b: pd.Series) -> Test:
    ka, kb = int(a.astype(bool).sum()), int(b.astype(bool).sum())
    table = [[ka, len(a) - ka], [kb, len(b) - kb]]
    p = float(stats.fisher_exact(table, alternative="two-sided").pvalue)
    return Test(point, column, f"{ka}/{len(a)}", f"{kb}/{len(b)}", p)


def _mean_test(point: int, column: str, a: pd.Series, b: pd.Series) -> Test | None:
    x = a[np.isfinite(a.astype(float))].astype(float)
    y = b[np.isfinite(b.astype(float))].astype(float)
    if len(x) < 2 or len(y) < 2:
        return None  # a t-test needs two values a side
    if x.std() == 0 and y.std() == 0:
        p = 1.0 if x.mean() == y.mean() else 0.0
    else:
        p = float(stats.ttest_ind(x, y, equal_var=False).pvalue)
    old, new = f"mean {x.mean():.4g} (n {len(x)})", f"{y.mean():.4g} (n {len(y)})"
    return Test(point, column, old, new, p)


def compare_episodes(
    committed: pd.DataFrame, fresh: pd.DataFrame, *, alpha: float = 0.01
) -> EpisodeComparison:
    """Test every point of ``fresh`` against ``committed`` (see the module docstring)."""
    out = EpisodeComparison(alpha=alpha)
    keys = ["point", "replication"]
    merged = committed.merge(fresh, on=keys, suffixes=("_a", "_b"))
    out.episodes = len(merged)
    if "success" in committed and "success" in fresh:
        out.same_outcomes = int((merged["success_a"] == merged["success_b"]).sum())
    out.unmatched_points = sorted(set(committed["point"]) ^ set(fresh["point"]))
    for point, old in committed.groupby("point", sort=True):
        new = fresh[fresh["point"] == point]
        if new.empty:
            continue
        for column in COUNT_COLUMNS:
            if column in old and column in new:
                out.tests.append(_count_test(int(point), column, old[column], new[column]))
        for column in MEAN_COLUMNS:
            if column in old and column in new:
                test = _mean_test(int(point), column, old[column], new[column])
                if test is not None:
                    out.tests.append(test)
    flags = holm_rejections([t.p_value for t in out.tests], alpha)
    out.rejected = [t for t, flag in zip(out.tests, flags, strict=True) if flag]
    return out
