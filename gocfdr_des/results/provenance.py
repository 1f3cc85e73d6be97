"""What produced a run: the config hash, the git commit, the numerical environment and the
run's ``manifest.json``."""

from __future__ import annotations

import hashlib
import json
import platform
import subprocess
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Protocol

from gocfdr_des import __version__
from gocfdr_des.results.environment import ENVIRONMENT_HEADING, environment, summary_lines


class Scenario(Protocol):
    """What a manifest reads of a loaded scenario (``scenario.loader.Scenario``; results sit
    below the scenario package and do not import it)."""

    name: str
    source: Any
    spec: Any
    points: Any
    swept_keys: Any


def git_commit() -> str | None:
    """The commit of the checkout this package runs from, or ``None`` outside one."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            cwd=Path(__file__).parent,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else None


def config_hash(scenario: Scenario) -> str:
    """Hash of every point's resolved spec: a resumed run must have the same one."""
    blob = json.dumps(
        [p.spec.model_dump(mode="json") for p in scenario.points], sort_keys=True
    ).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def utc_now() -> str:
    """The current UTC time as the manifest writes it (ISO 8601, whole seconds)."""
    return datetime.now(UTC).isoformat(timespec="seconds")


def manifest(scenario: Scenario, kind: str, executor: str, workers: int | None) -> dict[str, Any]:
    """The manifest of a run of ``scenario`` as study ``kind`` (finished fields come later)."""
    return {
        "scenario": scenario.name,
        "source": Path(scenario.source).as_posix(),
        "description": scenario.spec.description,
        "seed": scenario.spec.seed,
        "points": len(scenario.points),
        "swept_keys": scenario.swept_keys,
        "overrides": list(getattr(scenario, "overrides", ())),
        "config_hash": config_hash(scenario),
        "package_version": __version__,
        "git_commit": git_commit(),
        "python": platform.python_version(),
        "executor": executor,
        "workers": workers,
        "started_utc": utc_now(),
        "kind": kind,
        "environment": environment(),
    }


def finish(manifest: dict[str, Any], executor: str) -> None:
    """Record in ``manifest`` when the run finished and the executor that ran it."""
    manifest["finished_utc"] = utc_now()
    manifest["executor"] = executor


def overrides_note(manifest: dict[str, Any]) -> str:
    """A report paragraph listing the run's ``--set`` overrides ('' without any)."""
    overrides = manifest.get("overrides") or []
    if not overrides:
        return ""
    shown = ", ".join(f"`{text}`" for text in overrides)
    return (
        f"Overrides (`--set`): {shown}. The description above is the scenario file's text; "
        "the tables use the overridden values.\n"
    )


def paper_warning(manifest: dict[str, Any]) -> str:
    """A warning for a comparison with the paper when the run changed the scenario."""
    overrides = manifest.get("overrides") or []
    if not overrides:
        return ""
    return (
        "**Warning:** this run is no longer the paper's scenario (it overrides "
        f"{', '.join(f'`{t}`' for t in overrides)}); the published values are for the "
        "unchanged scenario, so differences from them are expected.\n"
    )


def environment_section(manifest: dict[str, Any]) -> str:
    """The report's closing section: the CPU, numpy's SIMD level, BLAS and the package
    versions the run was made with (from ``manifest["environment"]``)."""
    lines = summary_lines(manifest.get("environment"))
    return f"{ENVIRONMENT_HEADING}\n\n" + "\n".join(lines) + "\n"
