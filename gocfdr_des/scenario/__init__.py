"""Scenario schema, YAML loading, overrides and sweep expansion."""

from gocfdr_des.scenario.loader import Point, Scenario, load_scenario, parse_override
from gocfdr_des.scenario.schema import ScenarioSpec

__all__ = ["Point", "Scenario", "ScenarioSpec", "load_scenario", "parse_override"]
