"""CLAIMS.md covers every published value of scenarios/paper/reference/, its verdicts follow
the stated rules, and the success-rate intervals are Newcombe's (1998) hybrid score."""

from __future__ import annotations

import pandas as pd
import pytest
import yaml

from gocfdr_des.reporting.claims import Claim, _newcombe, build_claims, judge, success_name
from gocfdr_des.scenario.reference import load_reference, threshold_name

from helpers import PAPER, REPO


def _expected_idents() -> list[str]:
    """One identifier per entry of every reference file (bounds of a statement each)."""
    out = []
    for path in sorted((PAPER / "reference").glob("*.yaml")):
        raw = yaml.safe_load(path.read_text())
        reference = load_reference(path)
        out += [f"{path.stem}: {c.name}" for c in reference.cells]
        out += [f"{path.stem}: {threshold_name(k)}" for k in (raw.get("thresholds") or {})]
        out += [f"{path.stem}: {c['name']}" for c in raw.get("comparisons") or []]
        for c in raw.get("success_claims") or []:
            name = success_name(c["level"], c["baseline"], c["claim"])
            kinds = [k for k in ("at least", "up to") if k in c["claim"]]
            assert kinds, c
            out += [f"{path.stem}: {name} [{k}]" for k in kinds]
    assert len(out) >= 39
    return out


def test_claims_cover_every_reference_entry() -> None:
    claims = build_claims(REPO / "reports" / "paper", PAPER)
    assert sorted(c.ident for c in claims) == sorted(_expected_idents())
    assert all(c.verdict in ("reproduced", "partly", "not") and c.reason for c in claims)


def test_committed_claims_file_lists_every_reference_entry() -> None:
    text = (REPO / "reports" / "paper" / "CLAIMS.md").read_text()
    missing = [i for i in _expected_idents() if f"| {i} |" not in text]
    assert not missing, f"CLAIMS.md lacks {missing}: make reports (or gocfdr claims)"


def test_verdicts_follow_the_rules() -> None:
    sens = {"range_low": -90.0, "range_high": -50.0, "top_inputs": "a.b; c", "run": "s"}
    sens |= {"reproducing_input": "a.b", "reproducing_value": 0.6, "verified_output": -82.0}

    def verdict(**kw) -> str:
        claim = Claim(ident="x: y", source="", paper="", unit="%", **kw)
        judge(claim)
        return claim.verdict

    assert verdict(paper_value=-82.6, value=-80.0, ci=(-84.0, -76.0)) == "reproduced"
    assert verdict(paper_value=-82.6, value=-74.0, ci=(-76.0, -72.0), sensitivity=sens) == (
        "partly"
    )
    assert verdict(paper_value=-95.0, value=-74.0, ci=(-76.0, -72.0), sensitivity=sens) == "not"
    assert verdict(paper_value=-82.6, value=-74.0, ci=(-76.0, -72.0)) == "not"  # not analysed
    assert verdict(paper_value=122.8, value=122.9) == "reproduced"  # 0.08 % without a CI
    assert verdict(paper_value=12.2, value=12.73) == "not"  # 4.4 % without a CI
    assert verdict(paper_value=1.0, value=0.13, bound="below") == "reproduced"
    assert verdict(paper_value=12.0, value=14.0, ci=(-5.0, 30.0), bound="at_least") == "partly"
    assert verdict(paper_value=12.0, value=0.0, ci=(-20.0, 20.0), bound="at_least") == "not"


@pytest.mark.parametrize(
    ("a", "b", "expected"),
    [  # Newcombe (1998), Stat. Med. 17:873, Table II, method 10
        ((56, 70), (48, 80), (20.0, 5.24, 33.39)),
        ((9, 10), (3, 10), (60.0, 17.05, 80.90)),
    ],
)
def test_success_difference_interval_is_newcombes_hybrid_score(a, b, expected) -> None:
    goc = pd.Series({"successes": a[0], "episodes": a[1]})
    base = pd.Series({"successes": b[0], "episodes": b[1]})
    assert _newcombe(goc, base) == pytest.approx(expected, abs=0.01)


def test_the_batch_writes_claims_for_groups_with_reference_values(tmp_path) -> None:
    from gocfdr_des.scenario.loader import load_scenario
    from gocfdr_des.studies.batch import write_group_claims

    root = tmp_path / "reports"
    (root / "paper").mkdir(parents=True)
    for run in (REPO / "reports" / "paper").iterdir():
        if run.is_dir():
            (root / "paper" / run.name).symlink_to(run)
    scenarios = [load_scenario(PAPER / "table2_rgbd.yaml")]
    examples = REPO / "scenarios" / "examples" / "busy_pipeline.yaml"
    written = write_group_claims([*scenarios, load_scenario(examples)], root)
    assert written == [root / "paper" / "CLAIMS.md"]  # examples/ has no reference values
    assert "table2_paper: Table II end_to_end latency" in written[0].read_text()
