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


def run(scenario: Any, out_dir: Any = None, **kwargs: Any) -> RunResult:
    """Run a scenario (a path or a loaded :class:`Scenario`); see
    :func:`gocfdr_des.studies.run.run`."""
    from gocfdr_des.studies.run import run as _run

    return _run(scenario, out_dir, **kwargs)


__all__ = ["__version__", "load_scenario", "run"]
