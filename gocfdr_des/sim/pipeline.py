"""SimPy processes of the detection pipeline: camera, frame admission, and per-frame steps.

The camera captures at ``k / fps`` (plus a phase). Admission keeps at most
``max_in_flight`` frames in the pipeline; further captures are handled by the frame policy:
``skip`` drops them, ``latest`` keeps only the newest waiting capture, ``queue`` holds up to
``queue_capacity`` in FIFO order and drops the rest. Nothing queues without bound.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Generator
from dataclasses import dataclass

import simpy

from gocfdr_des.channel.link import Link
from gocfdr_des.detection import CostedStep
from gocfdr_des.results.records import FrameRecord, StageRecord


@dataclass
class Frame:
    index: int
    capture_s: float
    shows_fault: bool
    admitted_s: float | None = None
    done_s: float | None = None
    dropped: bool = False

    def record(self) -> FrameRecord:
        return FrameRecord(
            self.index, self.capture_s, self.shows_fault, self.admitted_s, self.done_s, self.dropped
        )


class DetectionPipeline:
    """Wires a camera, a UE device, an uplink :class:`Link` and an edge server into SimPy."""

    def __init__(
        self,
        env: simpy.Environment,
        steps: list[CostedStep],
        uplink: Link,
        *,
        fps_hz: float,
        first_capture_s: float,
        fault_time_s: float,
        edge_servers: int,
        ue_servers: int = 1,
        frame_policy: str = "skip",
        queue_capacity: int = 1,
        max_in_flight: int = 1,
        record_trace: bool = True,
    ):
        self.env = env
        self.steps = steps
        self.uplink = uplink
        self.devices = {
            "ue": simpy.Resource(env, capacity=ue_servers),
            "edge": simpy.Resource(env, capacity=edge_servers),
        }
        self.period_s = 1.0 / fps_hz
        self.first_capture_s = first_capture_s
        self.fault_time_s = fault_time_s
        self.frame_policy = frame_policy
        self.queue_capacity = 1 if frame_policy == "latest" else queue_capacity
        self.max_in_flight = max_in_flight
        self.record_trace = record_trace
        self.frames: list[Frame] = []
        self.trace: list[StageRecord] = []
        self.in_flight = 0
        self.waiting: deque[Frame] = deque()
        self.captured = 0
        self.dropped = 0
        self.processed = 0
        self.detected = env.event()
        self.detecting_frame: Frame | None = None

    # -- camera and admission -------------------------------------------------------
    def camera(self, stop_s: float) -> Generator[simpy.Event, object, None]:
        index = 0
        while True:
            capture_s = self.first_capture_s + index * self.period_s
            if capture_s > stop_s:
                return
            if capture_s > self.env.now:
                yield self.env.timeout(capture_s - self.env.now)
            frame = Frame(index, capture_s, capture_s >= self.fault_time_s)
            self.captured += 1
            if self.record_trace:
                self.frames.append(frame)
            self._admit(frame)
            index += 1

    def _admit(self, frame: Frame) -> None:
        if self.in_flight < self.max_in_flight:
            self._start(frame)
        elif self.frame_policy == "skip":
            self._drop(frame)
        elif self.frame_policy == "latest":
            while self.waiting:
                self._drop(self.waiting.popleft())
            self.waiting.append(frame)
        elif len(self.waiting) < self.queue_capacity:
            self.waiting.append(frame)
        else:
            self._drop(frame)

    def _drop(self, frame: Frame) -> None:
        frame.dropped = True
        self.dropped += 1

    def _start(self, frame: Frame) -> None:
        self.in_flight += 1
        frame.admitted_s = self.env.now
        self.env.process(self._process(frame))

    # -- one frame through the steps ------------------------------------------------
    def _process(self, frame: Frame) -> Generator[simpy.Event, object, None]:
        env = self.env
        for costed in self.steps:
            step = costed.step
            if step.when == "on_fault" and not frame.shows_fault:
                continue
            if step.is_transfer:
                transfer = yield from self.uplink.transfer(costed.payload_bytes or 0)
                request_s, start_s = transfer.request_s, transfer.start_s
                resource = self.uplink.name
            else:
                request_s = env.now
                device = self.devices[step.location]
                with device.request() as grant:
                    yield grant
                    start_s = env.now
                    yield env.timeout(costed.duration_s)
                resource = step.location
            if self.record_trace:
                self.trace.append(
                    StageRecord(
                        frame.index,
                        step.stage,
                        step.location,
                        resource,
                        request_s,
                        start_s,
                        env.now,
                        costed.payload_bytes,
                        costed.representation,
                    )
                )
        frame.done_s = env.now
        self.processed += 1
        self.in_flight -= 1
        if frame.shows_fault and self.detecting_frame is None:
            self.detecting_frame = frame
            self.detected.succeed(frame)
        if self.waiting:
            self._start(self.waiting.popleft())
