"""Shared test helpers (importable because pytest puts tests/ on sys.path)."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = REPO / "scenarios"
PAPER = SCENARIOS / "paper"


def shipped_scenarios() -> list[Path]:
    """Every runnable scenario file (profiles and reference values are not scenarios)."""
    files = sorted(SCENARIOS.glob("*/*.yaml"))
    return [f for f in files if f.parent.name not in ("profiles", "reference")]
