"""Shared test helpers (importable because pytest puts tests/ on sys.path)."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = REPO / "scenarios"
PAPER = SCENARIOS / "paper"

# Table II of the paper: (bandwidth MHz, scheme) -> (uplink ms, end-to-end ms); an uplink of
# None is printed there as "<1". Published values live in tests, never in the package.
PAPER_TABLE_II = {
    (1, "local_task"): (None, 122.8),
    (1, "local_motion"): (247.18, 637.3),
    (1, "edge"): (5218.9, 5314.7),
    (24, "local_task"): (None, 122.5),
    (24, "local_motion"): (14.65, 404.81),
    (24, "edge"): (308.98, 404.8),
    (431, "local_task"): (None, 122.5),
    (431, "local_motion"): (1.28, 391.44),
    (431, "edge"): (26.92, 122.74),
}


def shipped_scenarios() -> list[Path]:
    """Every runnable scenario file (profiles and reference values are not scenarios)."""
    files = sorted(SCENARIOS.glob("*/*.yaml"))
    return [f for f in files if f.parent.name not in ("profiles", "reference")]
