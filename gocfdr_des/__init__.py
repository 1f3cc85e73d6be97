"""gocfdr-des: a discrete-event simulator of goal-oriented wireless robotic fault detection
and recovery (the system of "Goal-oriented Communication for Fast and Robust Robotic Fault
Detection and Recovery")."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:
    from gocfdr_des.scenario.loader import Scenario
    from gocfdr_des.studies.run import RunResult


def load_scenario(path: Any, overrides: list[str] | None = None) -> Scenario:
    """Load and validate a scenario YAML (see :func:`gocfdr_des.scenario.load_scenario`)."""
    from gocfdr_des.scenario.loader import load_scenario as _load

    return _load(path, overrides)


def run(
    scenario: Any,
    out_dir: Any = None,
    *,
    overrides: list[str] | None = None,
    progress: bool = True,
    executor: str = "processes",
    workers: int | None = None,
    dask_address: str | None = None,
    resume: bool = False,
    limits: bool = True,
    force: bool = False,
) -> RunResult:
    """Run a scenario (a path or a loaded :class:`Scenario`) into ``out_dir``.

    ``overrides``: ``key=value`` texts applied to a scenario given by path; ``executor``:
    ``"serial"``, ``"processes"`` (a local pool of ``workers``, default one per core) or
    ``"dask"`` (``dask_address``); ``resume`` keeps the finished points of an earlier run
    of the same configuration in ``out_dir``; ``limits=False`` lifts the work and memory
    limits (:mod:`gocfdr_des.scenario.limits`); ``force`` writes into a non-empty folder that
    holds no run of this configuration. Safe to call from a plain script (no
    ``if __name__ == "__main__"`` guard needed). See :func:`gocfdr_des.studies.run.run`.
    """
    from gocfdr_des.studies.run import run as _run

    return _run(
        scenario,
        out_dir,
        overrides=overrides,
        progress=progress,
        executor=executor,
        workers=workers,
        dask_address=dask_address,
        resume=resume,
        limits=limits,
        force=force,
    )


__all__ = ["__version__", "load_scenario", "run"]
