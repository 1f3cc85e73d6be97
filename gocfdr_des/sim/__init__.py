"""The discrete-event side: SimPy processes and the engine that wires a point."""

from gocfdr_des.sim.engine import DetectionRun, simulate_detection, simulate_throughput

__all__ = ["DetectionRun", "simulate_detection", "simulate_throughput"]
