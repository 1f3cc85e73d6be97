"""The discrete-event side: SimPy processes (UE pipelines, shared link) and the engine."""

from gocfdr_des.sim.engine import DetectionRun, run_cell, simulate_detection, simulate_throughput

__all__ = ["DetectionRun", "run_cell", "simulate_detection", "simulate_throughput"]
