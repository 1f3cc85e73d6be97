"""The recovery-motion durations the co-simulation measured, as empirical distribution files.

Every attempt of a co-simulated episode that moves the robot has one ``execution`` stage row
(``cosim_stages.csv``): the recovery motion in physics from its first control tick to the
end of its last step, and for GoC after a motion-level recovery the hold at the twin's safe
waypoint until the way is clear. Its duration is one sample of ``t_exe`` (paper Sec. III-E)
for the episode's (task, fault type, framework); the FDR DES draws ``t_exe`` once per
attempt, so a sample per attempt is the same quantity.

:func:`write_motion_files` writes one file per key, ``<task>__<fault>__<framework>.csv``
(a ``seconds`` header, then one duration per line: the format of
:meth:`gocfdr_des.dists.Empirical.from_file`), and the index ``index.csv`` that
``fdr.recovery_motions`` reads (:mod:`gocfdr_des.scenario.motions`). The cosim kind writes
them under ``motion_durations/`` of its run; :func:`export_motions` rebuilds them from one
or more cosim run directories into another folder (``gocfdr cosim export-motions``).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd

from gocfdr_des.errors import ScenarioError
from gocfdr_des.results import files
from gocfdr_des.safe_read import read_csv_limited
from gocfdr_des.scenario.motions import INDEX_COLUMNS, INDEX_NAME, motion_file_name
from gocfdr_des.vocabulary import FAULT_LEVEL

__all__ = ["export_motions", "has_variants", "motion_samples", "write_motion_files"]

Key = tuple[str, str, str]  # task, fault, framework


def has_variants(episodes: pd.DataFrame) -> bool:
    """Whether a run's episodes carry ``fdr.variant`` labels (its motions have no key)."""
    return bool(
        "variant" in episodes.columns
        and episodes["variant"].astype("string").fillna("").ne("").any()
    )


def motion_samples(episodes: pd.DataFrame, stages: pd.DataFrame) -> dict[Key, list[float]]:
    """The measured recovery-motion durations per (task, fault type, framework), in the
    order of the stage rows (point, replication, attempt).

    Raises ``ValueError`` when the run has variants (a variant's motions have no key here).
    """
    if has_variants(episodes):
        raise ValueError(
            "recovery motions are keyed by task, fault and framework: a run with "
            "variants has no file per variant"
        )
    if stages.empty or "stage" not in stages.columns:
        return {}
    runs = episodes[["point", "replication", "task", "framework", "fault_kind"]]
    rows = stages[stages["stage"] == "execution"][["point", "replication", "start_s", "end_s"]]
    rows = rows.merge(runs, on=["point", "replication"], how="left", validate="many_to_one")
    out: dict[Key, list[float]] = {}
    for row in rows.itertuples(index=False):
        key = (str(row.task), str(row.fault_kind), str(row.framework))
        out.setdefault(key, []).append(float(row.end_s) - float(row.start_s))
    return out


def _samples_text(samples: Iterable[float], note: str) -> str:
    lines = [f"# {note}", "seconds", *(f"{v:.6f}" for v in samples)]
    return "\n".join(lines) + "\n"


def write_motion_files(
    samples: dict[Key, list[float]], out_dir: Path, source: str | dict[Key, str]
) -> Path:
    """One samples file per key and ``index.csv`` under ``out_dir``; returns the index path.

    ``source`` names the co-simulation report that measured a key (one name for all, or one
    per key), in its file and in the index.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    index_rows = []
    for key, values in sorted(samples.items()):
        task, fault, framework = key
        origin = source if isinstance(source, str) else source[key]
        name = motion_file_name(task, fault, framework)
        note = (
            f"recovery-motion durations of {framework} for {fault} in {task}, measured in "
            f"physics by the co-simulation ({origin}); one per executed attempt"
        )
        (out_dir / name).write_text(_samples_text(values, note), encoding="utf-8")
        rounded = np.array([round(v, 6) for v in values])
        index_rows.append(
            {
                "task": task,
                "fault": fault,
                "level": FAULT_LEVEL[fault],
                "framework": framework,
                "file": name,
                "n": len(values),
                "mean_s": f"{rounded.mean():.6f}",
                "std_s": f"{rounded.std(ddof=0):.6f}",
                "source": origin,
            }
        )
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(INDEX_COLUMNS), lineterminator="\n")
    writer.writeheader()
    writer.writerows(index_rows)
    index = out_dir / INDEX_NAME
    index.write_text(buffer.getvalue(), encoding="utf-8")
    return index


def _read_run(run_dir: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    episodes_csv, stages_csv = run_dir / files.COSIM_EPISODES_CSV, run_dir / files.COSIM_STAGES_CSV
    for path in (episodes_csv, stages_csv):
        if not path.exists():
            raise ScenarioError(f"{path} not found: {run_dir} is not a co-simulation run")
    return (
        read_csv_limited(episodes_csv, "episodes table"),
        read_csv_limited(stages_csv, "stages table"),
    )


def _indexed_files(out_dir: Path) -> list[Path]:
    """The motion files the ``index.csv`` of an earlier export in ``out_dir`` names."""
    try:
        text = (out_dir / INDEX_NAME).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return []
    names = [str(row.get("file") or "") for row in csv.DictReader(io.StringIO(text))]
    return [out_dir / n for n in names if Path(n).name == n and n.count("__") == 2]


def export_motions(run_dirs: Iterable[Path], out_dir: Path) -> Path:
    """The motion files of several cosim runs merged into ``out_dir`` (each key from one run
    only); returns the index path. The files of an earlier export that no run measured now
    (those its ``index.csv`` names) are removed; no other file is."""
    merged: dict[Key, list[float]] = {}
    sources: dict[Key, str] = {}
    for run_dir in run_dirs:
        episodes, stages = _read_run(Path(run_dir))
        try:
            samples = motion_samples(episodes, stages)
        except ValueError as error:
            raise ScenarioError(f"{run_dir}: {error}") from None
        for key in samples:
            if key in merged:
                raise ScenarioError(f"{run_dir}: {key} was measured by an earlier run as well")
        merged.update(samples)
        sources.update(dict.fromkeys(samples, Path(run_dir).name))
    out_dir.mkdir(parents=True, exist_ok=True)
    for stale in _indexed_files(out_dir):
        stale.unlink(missing_ok=True)
    return write_motion_files(merged, out_dir, sources)
