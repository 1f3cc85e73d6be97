"""Generated answers kept one JSON line each, keyed by (task, replication): a rerun resumes
and another selection of the same rows reuses them."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tqdm import tqdm

from gocfdr_des.results.store import read_jsonl

__all__ = ["Answerer", "all_cached", "cached_answers", "generate_all"]

Answerer = Callable[[dict[str, Any]], Any]
"""A held-out row -> its :class:`~gocfdr_des.slm.student.Generation`."""


def cached_answers(path: Path) -> dict[tuple[str, int], dict[str, Any]]:
    """The answers a ``gen_<variant>.jsonl`` already holds, by (task, replication)."""
    if not path.exists():
        return {}
    return {(item["task"], item["replication"]): item for item in read_jsonl(path)}


def all_cached(
    rows: list[dict[str, Any]], names: list[str], out: Path
) -> dict[str, list[dict[str, Any]]] | None:
    """Every variant in ``names`` answered for every row already (then no model need
    load), or None."""
    answers = {}
    for name in names:
        done = cached_answers(out / f"gen_{name}.jsonl")
        if any((r["task"], r["replication"]) not in done for r in rows):
            return None
        answers[name] = [done[(r["task"], r["replication"])] for r in rows]
    return answers


def generate_all(answer: Answerer, rows, path: Path) -> list[dict[str, Any]]:
    """Answers to ``rows``, one JSON line each in ``path``, keyed by (task, replication):
    answers already there are kept (a rerun resumes, another selection reuses them)."""
    done = cached_answers(path)
    todo = [r for r in rows if (r["task"], r["replication"]) not in done]
    with path.open("a") as fh:
        for row in tqdm(todo, desc=path.stem, unit="prompt"):
            gen = answer(row)
            item = {
                "task": row["task"],
                "replication": row["replication"],
                "text": gen.text,
                "tokens": gen.tokens,
                "wall_s": gen.wall_s,
            }
            fh.write(json.dumps(item) + "\n")
            fh.flush()
            done[(row["task"], row["replication"])] = item
    return [done[(r["task"], r["replication"])] for r in rows]
