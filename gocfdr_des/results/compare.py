"""A fresh report tree against the committed one, under the reproducibility contract.

Each run folder (one with a ``manifest.json``) gets one verdict:

- ``identical``: every file equal, provenance and wall-clock measurements masked (what the
  same lock on the same machine promises);
- ``reproduced``: a discrete-event study (latency, FDR, sensitivity) whose every number
  agrees within :data:`REL_TOL`; or a co-simulation whose per-point success, detection and
  collision counts no two-sided Fisher exact test, and whose mean FDR and detection times
  no Welch t-test, tells apart at a family-wise level of :data:`ALPHA` (Holm's correction
  over all tests of the run). Contact physics is chaotic: a last-bit difference in the CPU's
  arithmetic or in MuJoCo can flip one grasp, so its episodes are promised only as a
  statistical population across machines;
- ``differs``: neither; the first differences are named;
- ``missing``: a committed run the fresh tree does not have;
- ``skipped``: a committed run the fresh tree does not have and need not (``skip``: a run
  the batch leaves out, such as one with a language model in the loop).

Loose files (``CLAIMS.md``, the perception table) are compared as text; a ``CLAIMS.md``
whose co-simulation inputs were reproduced only statistically is ``derived`` when its
lines differ. What differs in the environment (packages, CPU, SIMD level) is named once.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gocfdr_des.errors import ScenarioError
from gocfdr_des.results.compare_files import IMAGE_SUFFIXES, file_difference, same_bytes
from gocfdr_des.results.environment import differences
from gocfdr_des.safe_read import MAX_LISTING_BYTES, read_csv_limited, read_json_limited

#: relative tolerance of every number of a discrete-event study across machines
REL_TOL = 1e-9
#: family-wise significance level of the co-simulation's statistical comparison
ALPHA = 0.01
#: per-episode table of the co-simulation (tested by :mod:`compare_episodes`)
EPISODES_CSV = "cosim_episodes.csv"
#: files a run folder holds that are no result (locks, resumable point files)
IGNORED_PARTS = frozenset({"points", ".gocfdr.lock"})


@dataclass(frozen=True)
class Verdict:
    """The comparison of one run folder or loose file."""

    name: str
    verdict: str
    details: tuple[str, ...] = ()
    kind: str | None = None

    @property
    def ok(self) -> bool:
        return self.verdict in {"identical", "reproduced", "derived", "skipped"}

    def line(self) -> str:
        detail = f": {'; '.join(self.details)}" if self.details else ""
        return f"{self.verdict:<10} {self.name}{detail}"


@dataclass
class TreeComparison:
    """Every verdict of a tree, and what differs in the environment."""

    verdicts: list[Verdict] = field(default_factory=list)
    environment: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(v.ok for v in self.verdicts)

    def lines(self) -> list[str]:
        head = (
            ["environment: same fingerprint"]
            if not self.environment
            else ["environment differs: " + "; ".join(self.environment)]
        )
        counts: dict[str, int] = {}
        for v in self.verdicts:
            counts[v.verdict] = counts.get(v.verdict, 0) + 1
        tally = ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))
        total = f"{len(self.verdicts)} compared: {tally}"
        return [*head, *(v.line() for v in self.verdicts), total]


def _files(run: Path) -> set[Path]:
    return {
        p.relative_to(run)
        for p in run.rglob("*")
        if p.is_file()
        and not (IGNORED_PARTS & set(p.relative_to(run).parts))
        and not p.name.endswith(".tmp")
    }


def _manifest_field(run: Path, key: str) -> Any:
    """One field of a run folder's manifest (``None`` when it cannot be read)."""
    try:
        manifest = read_json_limited(
            run / "manifest.json", MAX_LISTING_BYTES, "manifest", allow_non_finite=True
        )
    except ValueError:  # a ScenarioError: a file that is not a manifest of this tool
        return None
    return manifest.get(key) if isinstance(manifest, dict) else None


def _exact_differences(committed: Path, fresh: Path, names: set[Path]) -> dict[Path, str]:
    """The files of ``names`` that are not equal (provenance masked), and why."""
    found = {}
    for name in sorted(names):
        why = file_difference(committed / name, fresh / name, 0.0)
        if why is not None:
            found[name] = why
    return found


def compare_runs(committed: Path, fresh: Path, *, exact: bool = False, name: str = "") -> Verdict:
    """The verdict of one run folder (see the module docstring); ``exact``: only
    ``identical`` passes."""
    name = name or fresh.name
    kind = _manifest_field(committed, "kind")
    old, new = _files(committed), _files(fresh)
    missing = [f"only committed: {p}" for p in sorted(old - new)]
    missing += [f"only fresh: {p}" for p in sorted(new - old)]
    unequal = _exact_differences(committed, fresh, old & new)
    if not unequal and not missing:
        return Verdict(name, "identical", kind=kind)
    if exact:
        found = [f"{p}: {why}" for p, why in unequal.items()]
        return Verdict(name, "differs", tuple((missing + found)[:5]), kind)
    if kind == "cosim":
        return _cosim_verdict(committed, fresh, name, missing)
    # only the files that are not equal need the tolerance; figures are drawn from tables
    redrawn = sum(p.suffix in IMAGE_SUFFIXES for p in unequal)
    found = [
        f"{p}: {why}"
        for p in unequal
        if p.suffix not in IMAGE_SUFFIXES
        and (why := file_difference(committed / p, fresh / p, REL_TOL)) is not None
    ]
    if found or missing:
        return Verdict(name, "differs", tuple((missing + found)[:5]), kind)
    note = f"every number within rel {REL_TOL:g}"
    note += f"; {redrawn} figure(s) redrawn" if redrawn else ""
    return Verdict(name, "reproduced", (note,), kind)


def _cosim_verdict(committed: Path, fresh: Path, name: str, missing: list[str]) -> Verdict:
    from gocfdr_des.results.compare_episodes import compare_episodes

    if missing or not (committed / EPISODES_CSV).is_file():
        return Verdict(name, "differs", tuple(missing[:5]) or ("no episodes table",), "cosim")
    result = compare_episodes(
        read_csv_limited(committed / EPISODES_CSV, "episodes table"),
        read_csv_limited(fresh / EPISODES_CSV, "episodes table"),
        alpha=ALPHA,
    )
    verdict = "reproduced" if result.reproduced else "differs"
    return Verdict(name, verdict, tuple(result.lines()), "cosim")


def _run_folders(root: Path) -> dict[str, Path]:
    return {
        p.parent.relative_to(root).as_posix(): p.parent
        for p in root.rglob("manifest.json")
        if not (IGNORED_PARTS & set(p.relative_to(root).parts))
    }


def _loose_files(root: Path, runs: dict[str, Path]) -> dict[str, Path]:
    return {
        p.relative_to(root).as_posix(): p
        for p in root.rglob("*.md")
        if not any(p.is_relative_to(run) for run in runs.values())
    }


def _recorded_environment(runs: dict[str, Path]) -> dict[str, Any] | None:
    """The environment of the first run folder that records one."""
    recorded = (_manifest_field(run, "environment") for run in sorted(runs.values()))
    return next((env for env in recorded if env), None)


def compare_trees(
    committed: Path, fresh: Path, *, exact: bool = False, skip: tuple[str, ...] = ()
) -> TreeComparison:
    """Every run folder and loose report of ``fresh`` against ``committed`` (a committed run
    the fresh tree lacks is ``missing``, unless ``skip`` names it: a run this batch leaves
    out, such as one with a language model in the loop; loose files only the committed tree
    has, such as ``BENCHMARKS.md``, are not results of the run and are skipped)."""
    old_runs, new_runs = _run_folders(committed), _run_folders(fresh)
    unknown = [name for name in skip if name not in old_runs]
    if unknown:
        raise ScenarioError(
            f"--skip {unknown[0]!r} names no committed run of {committed} (give group/name, "
            "e.g. paper/cosim_task_level_slm)",
            path="--skip",
        )
    out = TreeComparison(
        environment=differences(_recorded_environment(old_runs), _recorded_environment(new_runs))
    )
    for name in sorted(old_runs | new_runs):
        if name in skip and name not in new_runs:
            out.verdicts.append(Verdict(name, "skipped", ("not run by this batch",)))
        elif name not in new_runs:
            out.verdicts.append(Verdict(name, "missing"))
        elif name not in old_runs:
            out.verdicts.append(Verdict(name, "differs", ("no committed run of this name",)))
        else:
            verdict = compare_runs(old_runs[name], new_runs[name], exact=exact, name=name)
            out.verdicts.append(verdict)
    statistical = {
        v.name.split("/")[0] for v in out.verdicts if v.kind == "cosim" and v.verdict != "identical"
    }
    new_loose = _loose_files(fresh, new_runs)
    for name, path in sorted(_loose_files(committed, old_runs).items()):
        if name in new_loose:
            out.verdicts.append(_loose_verdict(name, path, new_loose[name], exact, statistical))
    return out


def _loose_verdict(name: str, old: Path, new: Path, exact: bool, statistical: set[str]) -> Verdict:
    why = file_difference(old, new, 0.0 if exact else REL_TOL)
    if why is None:
        return Verdict(name, "identical" if same_bytes(old, new) else "reproduced")
    if not exact and name.split("/")[0] in statistical:
        return Verdict(
            name,
            "derived",
            (f"{why}; it summarises co-simulation runs that agree as populations",),
        )
    return Verdict(name, "differs", (why,))
