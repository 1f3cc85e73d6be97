"""Build a SimPy environment for one scenario point and scheme, run it, return records."""

from __future__ import annotations

from dataclasses import dataclass

import simpy

from gocfdr_des.channel.link import Link
from gocfdr_des.detection import DetectionModel
from gocfdr_des.errors import ScenarioError
from gocfdr_des.results.records import FrameRecord, StageRecord
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.sim.pipeline import DetectionPipeline


@dataclass(frozen=True)
class DetectionRun:
    """What one simulated point/scheme produced."""

    scheme: str
    bandwidth_hz: float
    fault_time_s: float
    detecting_frame: FrameRecord
    trace: tuple[StageRecord, ...]
    frames: tuple[FrameRecord, ...]
    frames_captured: int
    frames_dropped: int
    frames_processed: int

    @property
    def detection_latency_s(self) -> float:
        assert self.detecting_frame.done_s is not None
        return self.detecting_frame.done_s - self.fault_time_s

    def detecting_trace(self) -> list[StageRecord]:
        return [r for r in self.trace if r.frame == self.detecting_frame.frame]


def build_pipeline(
    spec: ScenarioSpec, scheme: str, env: simpy.Environment, *, record_trace: bool = True
) -> DetectionPipeline:
    model = DetectionModel(spec)
    uplink = Link(env, model.uplink, model.bandwidth_hz, name="uplink")
    sim = spec.simulation
    return DetectionPipeline(
        env,
        model.costed_steps(scheme),
        uplink,
        fps_hz=spec.camera.fps_hz,
        first_capture_s=spec.camera.first_capture_s,
        fault_time_s=sim.fault_time_s,
        edge_servers=spec.hardware.edge.servers,
        ue_servers=spec.hardware.ue.servers,
        frame_policy=sim.frame_policy,
        queue_capacity=sim.queue_capacity,
        max_in_flight=sim.max_in_flight,
        record_trace=record_trace,
    )


def simulate_detection(spec: ScenarioSpec, scheme: str) -> DetectionRun:
    """Run until the first frame that shows the fault has been fully processed."""
    env = simpy.Environment()
    pipeline = build_pipeline(spec, scheme, env)
    sim = spec.simulation
    deadline_s = sim.fault_time_s + sim.horizon_s
    env.process(pipeline.camera(stop_s=deadline_s))
    env.run(until=simpy.AnyOf(env, [pipeline.detected, env.timeout(deadline_s)]))
    frame = pipeline.detecting_frame
    if frame is None:
        bandwidth = spec.channel.uplink.bandwidth_hz
        raise ScenarioError(
            f"scheme {scheme!r} at {bandwidth:g} Hz detected no fault within the horizon "
            f"({sim.horizon_s:g} s after the fault); raise it or check the stage costs",
            path="simulation.horizon",
        )
    return DetectionRun(
        scheme=scheme,
        bandwidth_hz=spec.channel.uplink.bandwidth_hz,
        fault_time_s=sim.fault_time_s,
        detecting_frame=frame.record(),
        trace=tuple(pipeline.trace),
        frames=tuple(f.record() for f in pipeline.frames),
        frames_captured=pipeline.captured,
        frames_dropped=pipeline.dropped,
        frames_processed=pipeline.processed,
    )


def simulate_throughput(spec: ScenarioSpec, scheme: str, duration_s: float) -> DetectionPipeline:
    """Run the pipeline for ``duration_s`` of simulated time without recording (benchmarks)."""
    env = simpy.Environment()
    pipeline = build_pipeline(spec, scheme, env, record_trace=False)
    env.process(pipeline.camera(stop_s=duration_s))
    env.run(until=duration_s)
    return pipeline
