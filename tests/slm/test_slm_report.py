"""The SLM evaluation tests the paper's comparisons with exact tests and intervals checked
against closed forms and a published example, and reports them."""

from __future__ import annotations

import json

import pytest

from gocfdr_des.slm.comparisons import newcombe_interval, paper_comparisons
from gocfdr_des.slm.eval_report import report_text as _report
from gocfdr_des.slm.eval_report import wilson_interval

from helpers import REPO

ADAPTER_DIR = REPO / "models" / "slm"


def _count(k: int, n: int) -> dict:
    return {"k": k, "rate": k / n, "wilson95": wilson_interval(k, n)}


def _summary(n: int, success: dict[str, int]) -> dict:
    names = ("parses", "schema_valid", "twin_ok", "agree", "success")
    results = {
        variant: {
            "n": n,
            **{name: _count(k if name == "success" else n, n) for name in names},
            "tokens_per_s": None if variant == "teacher" else 5.0,
        }
        for variant, k in success.items()
    }
    return {"prompts": n, "results": results}


def test_newcombe_interval_matches_the_published_example() -> None:
    # Newcombe (1998), Table II, example (a): 56/70 against 48/80, method 10: [0.0524, 0.3339]
    lo, hi = newcombe_interval(56, 70, 48, 80)
    assert lo == pytest.approx(0.0524, abs=5e-4) and hi == pytest.approx(0.3339, abs=5e-4)


def test_fisher_p_values_match_the_hypergeometric_closed_form() -> None:
    from scipy.stats import hypergeom

    summary = _summary(20, {"lora": 10, "teacher": 18})
    (c,) = paper_comparisons(summary["results"], ("lora",))
    assert c["claim"] == "less" and c["k"] == [10, 18]
    # one-sided: P(X <= 10) for X the challenger's successes among the 28 with 20 drawn of 40
    assert c["fisher_p_one_sided"] == pytest.approx(hypergeom(40, 28, 20).cdf(10))
    assert c["fisher_p_one_sided"] < 0.05 and not c["non_inferior"]


def test_distillation_is_compared_with_the_teacher_and_with_the_fine_tune() -> None:
    summary = _summary(100, {"finetuned": 72, "distilled": 93, "teacher": 92})
    comparisons = paper_comparisons(summary["results"], ("finetuned", "distilled"))
    claims = [(c["challenger"], c["reference"], c["claim"]) for c in comparisons]
    assert claims == [
        ("finetuned", "teacher", "less"),
        ("distilled", "teacher", "non-inferior"),
        ("distilled", "finetuned", "greater"),
    ]
    assert comparisons[1]["non_inferior"]  # +1 point, the interval's low end above -10
    assert comparisons[2]["fisher_p_one_sided"] < 0.01
    report = _report({**summary, "comparisons": comparisons})
    assert "| distilled (93/100) | teacher (92/100) | not worse by" in report


@pytest.mark.parametrize("split", ["test", "test_unseen"])
def test_the_committed_evaluation_report_is_what_its_figures_give(split: str) -> None:
    summary = json.loads((ADAPTER_DIR / f"eval_{split}.json").read_text())
    assert _report(summary) == (ADAPTER_DIR / f"EVAL_{split}.md").read_text()


def test_the_committed_model_card_is_what_its_files_give() -> None:
    from gocfdr_des.slm.model_card import card_text

    assert card_text(ADAPTER_DIR) == (ADAPTER_DIR / "MODEL_CARD.md").read_text()


def test_answers_are_compared_with_the_reference_prompt_by_prompt(tmp_path) -> None:
    from gocfdr_des.slm.evaluate import REFERENCE_ANSWERS, _equal_to_reference

    reference = [
        {"variant": "adapter", "task": "t", "replication": 1, "text": "a"},
        {"variant": "adapter", "task": "t", "replication": 2, "text": "b"},
        {"variant": "base", "task": "t", "replication": 1, "text": "c"},
    ]
    (tmp_path / REFERENCE_ANSWERS).write_text("".join(json.dumps(r) + "\n" for r in reference))
    rows = [{"task": "t", "replication": k} for k in (1, 2, 3)]
    answers = {
        "lora": [{"text": "a"}, {"text": "x"}, {"text": "y"}],  # prompt 3 has no reference
        "base": [{"text": "c"}, {"text": "c"}, {"text": "c"}],
        "teacher": [{"text": "t"}] * 3,
    }
    equal = _equal_to_reference(answers, rows, {"lora": tmp_path})
    assert equal == {"lora": [1, 2], "base": [1, 1]}
    assert _equal_to_reference(answers, rows, {}) == {}


def test_a_rescoring_rerun_loads_no_model(tmp_path, monkeypatch) -> None:
    import gocfdr_des.slm.student as student
    from gocfdr_des.slm.evaluate import EvalConfig, _generate_variants

    def no_model(*args, **kwargs):
        raise AssertionError("the model was loaded although every answer is cached")

    monkeypatch.setattr(student, "load_base", no_model)
    rows = [{"task": "t", "replication": k} for k in (1, 2)]
    for name in ("base", "lora"):
        answers = [
            {**r, "text": f"{name}{r['replication']}", "tokens": 3, "wall_s": 0.5} for r in rows
        ]
        (tmp_path / f"gen_{name}.jsonl").write_text("".join(json.dumps(a) + "\n" for a in answers))
    config = EvalConfig(prompts=2, variants=("base", "lora"))
    answers, generation_s = _generate_variants(rows, {"lora": tmp_path}, tmp_path, config)
    assert [a["text"] for a in answers["lora"]] == ["lora1", "lora2"] and generation_s == 2.0
    (tmp_path / "gen_lora.jsonl").write_text("")  # one answer missing: the model must load
    with pytest.raises(AssertionError, match="the model was loaded"):
        _generate_variants(rows, {"lora": tmp_path}, tmp_path, config)
