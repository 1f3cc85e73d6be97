"""Compare two report trees file by file; provenance fields aside, every file must match.

``python scripts/diff_reports.py BEFORE AFTER`` prints one line per differing, missing or
extra file and exits 1 if any, 0 if the trees agree. ``manifest.json`` is compared without
its provenance fields (commit, times, executor, Python version); PNG and GIF files are
compared by their pixels, so that a changed library version stamp is not a difference.
"""

from __future__ import annotations

import json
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
}


def _manifest(path: Path) -> dict:
    data = json.loads(path.read_text())
    return {k: v for k, v in data.items() if k not in PROVENANCE}


def _pixels(path: Path) -> bytes:
    from PIL import Image, ImageSequence

    with Image.open(path) as image:
        return b"".join(frame.convert("RGBA").tobytes() for frame in ImageSequence.Iterator(image))


def same(a: Path, b: Path) -> bool:
    if a.name == "manifest.json":
        return _manifest(a) == _manifest(b)
    if a.suffix in {".png", ".gif"}:
        return a.read_bytes() == b.read_bytes() or _pixels(a) == _pixels(b)
    return a.read_bytes() == b.read_bytes()


def compare(before: Path, after: Path) -> list[str]:
    files_a = {p.relative_to(before) for p in before.rglob("*") if p.is_file()}
    files_b = {p.relative_to(after) for p in after.rglob("*") if p.is_file()}
    skip = {p for p in files_a | files_b if "points" in p.parts}  # the point store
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
