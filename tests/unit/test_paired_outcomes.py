"""The recovery model against the teacher on paired episodes: counts and the exact McNemar
test, checked against the binomial closed form."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from gocfdr_des.results.paired import paired_markdown, paired_outcomes


def _episodes(model_wins: list[bool], teacher_wins: list[bool], task: str = "t") -> pd.DataFrame:
    rows = []
    for model, wins in (("slm", model_wins), (None, teacher_wins)):
        for replication, success in enumerate(wins):
            rows.append(
                {
                    "framework": "goc",
                    "task": task,
                    "level": "task",
                    "replication": replication,
                    "success": success,
                    "cosim.recovery_model": model,
                    "model_calls": 2 if model else None,
                    "model_invalid": 1 if model and not success else (0 if model else None),
                }
            )
    return pd.DataFrame(rows)


def test_discordant_pairs_all_one_way_give_the_binomial_tail() -> None:
    # 10 pairs only the teacher wins, 5 both: p = 2 * 0.5**10 (two-sided, exact)
    table = paired_outcomes(_episodes([False] * 10 + [True] * 5, [True] * 15))
    row = table[table["task"] == "t"].iloc[0]
    assert (row["pairs"], row["both"], row["only_teacher"], row["only_model"]) == (15, 5, 10, 0)
    assert row["mcnemar_p"] == pytest.approx(2 * 0.5**10)
    assert row["model_invalid"] == 10 and row["model_calls"] == 30


def test_balanced_discordance_is_no_evidence_and_ties_give_one() -> None:
    balanced = paired_outcomes(_episodes([True, False, True, False], [False, True, False, True]))
    assert balanced.iloc[0]["mcnemar_p"] == pytest.approx(1.0)
    same = paired_outcomes(_episodes([True, False], [True, False]))
    assert same.iloc[0]["mcnemar_p"] == 1.0 and same.iloc[0]["neither"] == 1


def test_the_pooled_row_adds_the_tasks() -> None:
    a = _episodes([True, True, False], [True, False, True], task="a")
    b = _episodes([False, False], [True, True], task="b")
    table = paired_outcomes(pd.concat([a, b], ignore_index=True)).set_index("task")
    assert table.loc["all", "pairs"] == 5
    assert table.loc["all", "only_teacher"] == table.loc["a", "only_teacher"] + 2
    expected = math.comb(4, 1) * 0.5**4 * 2 + 0.5**4 * 2  # P(X <= 1) twice, n = 4
    assert table.loc["all", "mcnemar_p"] == pytest.approx(expected)
    assert "| goc | all | 5 |" in paired_markdown(table.reset_index())


def test_no_pairing_without_both_sides_or_with_another_swept_key() -> None:
    only_model = _episodes([True], [])
    assert paired_outcomes(only_model).empty
    assert paired_outcomes(_episodes([True], [True]).drop(columns="cosim.recovery_model")).empty
    doubled = pd.concat([_episodes([True], [True])] * 2, ignore_index=True)
    assert paired_outcomes(doubled).empty  # which pair is meant is not defined
    assert paired_markdown(pd.DataFrame()) == ""
