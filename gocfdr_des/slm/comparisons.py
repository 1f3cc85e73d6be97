"""The comparisons the paper makes between recovery models, tested (Sec. V-D ablation).

The paper's claims are orderings of task success: the fine-tuned SLM well below its teacher
LLM (72 % against 92 %), distillation lifting it (to about 92 %), the distilled SLM close to
the teacher. Each is tested here on the held-out successes with

* Fisher's exact test (:func:`scipy.stats.fisher_exact`) on the 2x2 table of successes and
  failures: two-sided, and one-sided in the direction the paper claims;
* the difference of the two rates with Newcombe's hybrid score interval (his method 10, from
  the two Wilson intervals; Newcombe 1998, Stat. Med. 17:873) and a non-inferiority verdict
  against the margin :data:`NON_INFERIORITY_MARGIN`, fixed before any result was seen: the
  challenger is non-inferior when the interval's lower end lies above minus the margin.

The samples are independent draws per variant only in the sense of the test; the prompts are
the same for every variant (a paired design), which makes these tests conservative.
"""

from __future__ import annotations

import math
from typing import Any

from scipy.stats import fisher_exact

from gocfdr_des.slm.eval_report import wilson_interval

__all__ = ["NON_INFERIORITY_MARGIN", "compare", "newcombe_interval", "paper_comparisons"]

NON_INFERIORITY_MARGIN = 0.10
"""Ten points of success rate: "within a few points of the teacher" made a number."""


def newcombe_interval(k1: int, n1: int, k2: int, n2: int) -> tuple[float, float]:
    """95 % interval of p1 - p2 from the two Wilson intervals (Newcombe's method 10)."""
    p1, p2 = k1 / n1, k2 / n2
    l1, u1 = wilson_interval(k1, n1)
    l2, u2 = wilson_interval(k2, n2)
    d = p1 - p2
    return (
        d - math.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2),
        d + math.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2),
    )


def compare(challenger: str, reference: str, results: dict[str, Any], claim: str) -> dict:
    """``challenger`` against ``reference`` on success: the rates, their difference with its
    interval, Fisher's p two-sided and one-sided for ``claim`` ('greater': the challenger is
    above; 'less': below; 'non-inferior'), and the verdict at the margin."""
    a, b = results[challenger]["success"], results[reference]["success"]
    ka, na, kb, nb = a["k"], results[challenger]["n"], b["k"], results[reference]["n"]
    table = [[ka, na - ka], [kb, nb - kb]]
    lo, hi = newcombe_interval(ka, na, kb, nb)
    side = {"greater": "greater", "less": "less", "non-inferior": "greater"}[claim]
    return {
        "challenger": challenger,
        "reference": reference,
        "claim": claim,
        "k": [ka, kb],
        "n": [na, nb],
        "difference": ka / na - kb / nb,
        "newcombe95": [lo, hi],
        "fisher_p_two_sided": float(fisher_exact(table).pvalue),
        "fisher_p_one_sided": float(fisher_exact(table, alternative=side).pvalue),
        "non_inferior": lo > -NON_INFERIORITY_MARGIN,
        "margin": NON_INFERIORITY_MARGIN,
    }


def _scored(results: dict[str, Any], label: str) -> str | None:
    """The variant of ``label`` to compare: free decoding when scored, else constrained."""
    for name in (label, f"{label}+constrained"):
        if name in results:
            return name
    return None


def paper_comparisons(results: dict[str, Any], labels: tuple[str, ...]) -> list[dict]:
    """Each adapter against the teacher (the paper: fine-tuned below it, distilled close to
    it: 'less' for the first adapter, 'non-inferior' for later ones) and each adapter
    against the one before it (distillation lifts: 'greater')."""
    out = []
    variants = [v for v in (_scored(results, label) for label in labels) if v is not None]
    for i, variant in enumerate(variants):
        out.append(compare(variant, "teacher", results, "less" if i == 0 else "non-inferior"))
        if i:
            out.append(compare(variant, variants[i - 1], results, "greater"))
    return out
