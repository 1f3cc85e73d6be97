"""The verdict of one claim of ``CLAIMS.md`` (:data:`RULES`) and its one-line reason."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from gocfdr_des.reporting.claims import Claim

#: relative tolerance for a value without a confidence interval (a deterministic closed
#: form or a single static replication): the paper prints 3-5 significant digits
DETERMINISTIC_TOLERANCE = 0.015
RULES = (
    "Verdict rules. A value claim is **reproduced** when the paper's value lies inside the "
    "simulator's 95 % confidence interval (for a value without one, a deterministic closed "
    f"form or a single static run, within {DETERMINISTIC_TOLERANCE:.1%} of it); **partly** "
    "when it lies outside that but inside the sensitivity range (the span of the output over "
    "every evaluation of the sensitivity analysis: the inputs within their stated ranges can "
    "produce it); **not** otherwise, including every claim whose output was not analysed. A "
    "bound claim ('<1 ms', 'at least +12') is reproduced when the whole interval satisfies "
    "it, partly when the point value or the sensitivity range does, not otherwise."
)


def _within(value: float, span: tuple[float, float]) -> bool:
    return min(span) <= value <= max(span)


def judge(claim: Claim) -> None:
    """Set the claim's verdict and reason by :data:`RULES`."""
    paper, value, sens = claim.paper_value, claim.value, claim.sensitivity
    if value is None or paper is None:
        claim.verdict, claim.reason = "not", "no run of this claim in the report tree"
        return
    span = None
    if sens is not None:
        span = (float(sens["range_low"]), float(sens["range_high"]))
    top = _top_input(sens)
    if claim.bound:
        holds = (lambda x: x < paper) if claim.bound == "below" else (lambda x: x >= paper)
        lows = [value] if claim.ci is None else list(claim.ci)
        if all(holds(x) for x in lows):
            claim.verdict, claim.reason = "reproduced", "the bound holds over the interval"
        elif holds(value) or (span is not None and any(holds(x) for x in span)):
            claim.verdict = "partly"
            claim.reason = "the bound holds at the point value or within the sensitivity range"
        else:
            claim.verdict = "not"
            claim.reason = f"bound fails by {abs(value - paper):.3g} {claim.unit}{top}"
        return
    unit = "pts" if claim.unit in ("%", "pp") else claim.unit
    gap = value - paper
    if claim.ci is not None and _within(paper, claim.ci):
        claim.verdict, claim.reason = "reproduced", "paper value inside the 95 % CI"
        return
    if claim.ci is None and abs(gap) <= DETERMINISTIC_TOLERANCE * abs(paper):
        claim.verdict = "reproduced"
        claim.reason = f"within {abs(gap) / abs(paper):.2%} of the paper (no CI: deterministic)"
        return
    if span is not None and _within(paper, span):
        claim.verdict = "partly"
        reach = sens.get("reproducing_input") if sens else None
        if isinstance(reach, str) and reach:
            claim.reason = f"gap {gap:+.3g} {unit}; " + _reach_words(claim, sens, paper, unit)
        elif sens.get("settings"):  # a swept baseline input (claims: sweep)
            claim.reason = (
                f"gap {gap:+.3g} {unit}; the paper's value lies between settings of "
                f"`{sens['top_inputs']}` ({sens['settings']})"
            )
        else:
            claim.reason = (
                f"gap {gap:+.3g} {unit}; no single input reaches it, a combination in "
                f"the design does (closest {float(sens['closest_evaluated']):.4g}){top}"
            )
        return
    claim.verdict = "not"
    where = "not analysed" if sens is None else "outside the sensitivity range"
    claim.reason = f"gap {gap:+.3g} {unit}, {where}{top}"


def _reach_words(claim: Claim, sens: dict[str, Any], paper: float, unit: str) -> str:
    """Whether the single input the analysis found reaches the paper's value when the claim
    is re-simulated with it. The re-simulation is one point estimate at the analysis'
    reduced runs, with no interval of its own, so it must come within the deterministic
    tolerance of the paper's value; otherwise the words say how close it came."""
    name, setting = sens["reproducing_input"], float(sens["reproducing_value"])
    verified = float(sens.get("verified_output", float("nan")))
    if not math.isfinite(verified):
        return f"`{name}` = {setting:.4g} reaches it in the design (not re-simulated)"
    if abs(verified - paper) <= DETERMINISTIC_TOLERANCE * abs(paper):
        return f"`{name}` = {setting:.4g} reaches it (re-simulated {verified:.4g})"
    return (
        f"the closest single input, `{name}` = {setting:.4g}, misses it when "
        f"re-simulated ({verified:.4g}, {verified - paper:+.3g} {unit} from the paper)"
    )


def _top_input(sens: dict[str, Any] | None) -> str:
    if not sens or not isinstance(sens.get("top_inputs"), str) or not sens["top_inputs"]:
        return ""
    return f"; moved most by `{sens['top_inputs'].split('; ')[0]}`"
