"""Run one replication of one scheme and turn its state into flat records."""

from __future__ import annotations

from dataclasses import dataclass

from gocfdr_des.errors import ScenarioError
from gocfdr_des.results.records import FrameRecord, StageRecord
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.sim.cell import CellRun, build_cell
from gocfdr_des.sim.frames import Fault, Frame
from gocfdr_des.sim.ue import UEPipeline


def frame_record(frame: Frame) -> FrameRecord:
    return FrameRecord(
        frame.index,
        frame.capture_s,
        frame.shows_fault,
        frame.admitted_s,
        frame.done_s,
        frame.dropped,
        frame.ue,
    )


@dataclass(frozen=True)
class DetectionRun:
    """One fault's detection at one UE (the single-fault view of a cell run)."""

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
        frame = self.detecting_frame
        return [r for r in self.trace if r.frame == frame.frame and r.ue == frame.ue]


def run_cell(spec: ScenarioSpec, scheme: str, replication: int = 0, **options) -> CellRun:
    """Build and run one replication; unfinished detections are left for the caller."""
    cell = build_cell(spec, scheme, replication, **options)
    cell.run()
    return cell


def _horizon_error(spec: ScenarioSpec, scheme: str, undetected: list[Fault]) -> ScenarioError:
    bandwidth = spec.channel.uplink.bandwidth_hz
    return ScenarioError(
        f"scheme {scheme!r} at {bandwidth:g} Hz left {len(undetected)} fault(s) undetected "
        f"within the horizon ({spec.simulation.horizon_s:g} s after the last fault); raise it "
        "or check the stage costs",
        path="simulation.horizon",
    )


def simulate_detection(spec: ScenarioSpec, scheme: str, replication: int = 0) -> DetectionRun:
    """The first fault of the cell, with its UE's full frame trace (the single-link view)."""
    cell = run_cell(spec, scheme, replication)
    if not cell.faults:
        raise ScenarioError("the scenario generates no fault to detect", path="cell.faults")
    fault = min(cell.faults, key=lambda f: (f.time_s, f.ue))
    pipeline: UEPipeline = cell.ues[fault.ue]
    if fault.frame is None:
        raise _horizon_error(spec, scheme, cell.undetected)
    records: list[StageRecord] = []
    for frame in pipeline.frames:
        records.extend(frame.steps)
    return DetectionRun(
        scheme=scheme,
        bandwidth_hz=spec.channel.uplink.bandwidth_hz,
        fault_time_s=fault.time_s,
        detecting_frame=frame_record(fault.frame),
        trace=tuple(records),
        frames=tuple(frame_record(f) for f in pipeline.frames),
        frames_captured=pipeline.captured,
        frames_dropped=pipeline.dropped,
        frames_processed=pipeline.processed,
    )


def simulate_throughput(spec: ScenarioSpec, scheme: str, duration_s: float) -> CellRun:
    """Run every UE for ``duration_s`` with every frame on the fault path, without records
    (the load of the benchmarks)."""
    cell = build_cell(
        spec,
        scheme,
        0,
        record_frames=False,
        faults_enabled=False,
        camera_stop_s=duration_s,
        every_frame_faulty=True,
    )
    cell.env.run(until=duration_s)
    return cell
