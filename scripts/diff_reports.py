"""Compare two report trees file by file; provenance fields aside, every file must match.

``python scripts/diff_reports.py BEFORE AFTER`` prints one line per differing, missing or
extra file and exits 1 if any, 0 if the trees agree. ``manifest.json`` is compared without
its provenance fields (commit, times, executor, Python version); PNG and GIF files are
compared by their pixels, so that a changed library version stamp is not a difference.
Wall-clock measurements (``wall_s``, ``build_s``, real-time factors) are measurements of the
machine, not results: their CSV columns, the ``RTF`` column of Markdown tables and the
real-time-factor sentence of a report are masked before comparing, and so is the commit
that a report names.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

PROVENANCE = {
    "git_commit",
    "started_utc",
    "finished_utc",
    "python",
    "executor",
    "workers",
    "package_version",
    "source",
    "kind",  # recorded by every study kind since the restructure
}
WALL_CLOCK_COLUMNS = {"wall_s", "build_s", "real_time_factor", "real_time_factor_median"}


def _manifest(path: Path) -> dict:
    data = json.loads(path.read_text())
    return {k: v for k, v in data.items() if k not in PROVENANCE}


def _pixels(path: Path) -> bytes:
    from PIL import Image, ImageSequence

    with Image.open(path) as image:
        return b"".join(frame.convert("RGBA").tobytes() for frame in ImageSequence.Iterator(image))


def _csv_rows(path: Path) -> list[list[str]]:
    import csv

    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        return rows
    keep = [i for i, name in enumerate(rows[0]) if name not in WALL_CLOCK_COLUMNS]
    return [[row[i] for i in keep if i < len(row)] for row in rows]


def _markdown_lines(path: Path) -> list[str]:
    out, rtf_column = [], None
    for line in path.read_text().splitlines():
        line = re.sub(r"\(commit `[0-9a-f]+`\)", "(commit `...`)", line)  # provenance
        if line.startswith("Real-time factor"):
            continue
        if line.startswith("|"):
            cells = line.split("|")
            if "RTF" in [c.strip() for c in cells]:
                rtf_column = [c.strip() for c in cells].index("RTF")
            if rtf_column is not None and len(cells) > rtf_column:
                cells = cells[:rtf_column] + cells[rtf_column + 1 :]
            line = "|".join(cells)
        else:
            rtf_column = None
        out.append(line)
    return out


def same(a: Path, b: Path) -> bool:
    if a.read_bytes() == b.read_bytes():
        return True
    if a.name == "manifest.json":
        return _manifest(a) == _manifest(b)
    if a.suffix == ".csv":
        return _csv_rows(a) == _csv_rows(b)
    if a.suffix == ".md":
        return _markdown_lines(a) == _markdown_lines(b)
    if a.suffix in {".png", ".gif"}:
        return _pixels(a) == _pixels(b)
    return False


def compare(before: Path, after: Path) -> list[str]:
    files_a = {p.relative_to(before) for p in before.rglob("*") if p.is_file()}
    files_b = {p.relative_to(after) for p in after.rglob("*") if p.is_file()}
    skip = {p for p in files_a | files_b if "points" in p.parts or p.name == ".gocfdr.lock"}
    out = [f"only in {before}: {p}" for p in sorted(files_a - files_b - skip)]
    out += [f"only in {after}: {p}" for p in sorted(files_b - files_a - skip)]
    out += [
        f"differs: {p}"
        for p in sorted((files_a & files_b) - skip)
        if not same(before / p, after / p)
    ]
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.splitlines()[2])
        return 2
    before, after = Path(argv[0]), Path(argv[1])
    problems = compare(before, after)
    for line in problems:
        print(line)
    files = sum(1 for p in before.rglob("*") if p.is_file() and "points" not in p.parts)
    print(f"{files} files compared: {len(problems)} difference(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
