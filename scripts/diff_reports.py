"""Compare two report trees for identical results (provenance and wall-clock masked).

``python scripts/diff_reports.py BEFORE AFTER`` prints one line per run folder and loose
report, names what differs in the recorded environment, and exits 1 if any result differs.
It is ``gocfdr diff --exact BEFORE AFTER``: use it to check that a change left results
byte-identical on one machine; ``gocfdr diff`` without ``--exact`` applies the tolerances
that hold across machines (docs/reproducibility.md).
"""

from __future__ import annotations

import sys
from pathlib import Path

from gocfdr_des.results.compare import compare_trees


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.splitlines()[2])
        return 2
    before, after = Path(argv[0]), Path(argv[1])
    # the runs with the recovery SLM in the loop are left out by regen_reports.sh
    model_runs = tuple(
        p.parent.relative_to(before).as_posix()
        for p in before.glob("*/*/scenario.resolved.json")
        if "recovery_model" in p.read_text()
        and not (after / p.parent.relative_to(before)).is_dir()
    )
    result = compare_trees(before, after, exact=True, skip=model_runs)
    print("\n".join(result.lines()))
    return 0 if result.ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
