"""One UE's detection pipeline as SimPy processes: camera, frame admission, steps.

The camera captures periodically (tick ``k / fps`` plus phase, delayed by a fresh
half-normal ``|N(0, jitter)|``, so never early) or, with
``trigger: fault``, once at each fault. Admission keeps at most ``max_in_flight`` frames in
the pipeline; the frame policy handles further captures (``skip`` drops them, ``latest``
keeps only the newest waiting capture, ``queue`` holds up to ``queue_capacity`` FIFO).
Consecutive compute steps at one location run in one hold of that device (a frame's edge
stages occupy one GPU); transfers go through the cell's shared link, which owns them.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Generator
from dataclasses import dataclass
from typing import Any

import numpy as np
import simpy

from gocfdr_des.channel.shared_link import Radio, SharedLink
from gocfdr_des.offloading.scheme_costs import CostedStep
from gocfdr_des.results.records import StageRecord
from gocfdr_des.sim.edge_server import EdgeServer, batches_group, serve_group
from gocfdr_des.sim.frames import Fault, Frame
from gocfdr_des.sim.gpu_pool import GpuPool
from gocfdr_des.sim.step_groups import group_steps, plan_groups

_JITTER_CHUNK = 256  # camera jitter draws per chunk


@dataclass(frozen=True)
class CameraTiming:
    period_s: float
    first_capture_s: float
    jitter_s: float = 0.0
    trigger: str = "periodic"


@dataclass(frozen=True)
class Admission:
    frame_policy: str = "skip"
    queue_capacity: int = 1
    max_in_flight: int = 1


class UEPipeline:
    """Camera, UE device and the per-frame steps of one UE."""

    def __init__(
        self,
        env: simpy.Environment,
        ue: int,
        steps: list[CostedStep],
        *,
        link: SharedLink,
        radio: Radio,
        edge: GpuPool,
        camera: CameraTiming,
        server: EdgeServer | None = None,
        admission: Admission,
        faults: list[Fault],
        cost_rng: np.random.Generator,
        camera_rng: np.random.Generator,
        ue_servers: int = 1,
        edge_priority: bool = False,
        record_frames: bool = True,
        on_detect: Callable[[Fault], None] | None = None,
        every_frame_faulty: bool = False,
        detection_probability: Callable[[Fault], float] | None = None,
        detection_rng: np.random.Generator | None = None,
        on_verdict: Callable[[Fault], None] | None = None,
        observe: Callable[[float], list[Fault]] | None = None,
        on_clear_check: Callable[[Frame], None] | None = None,
    ):
        self.env = env
        self.ue = ue
        self.groups = group_steps(steps)
        self._steps_plan = plan_groups(self.groups)
        self.scheme: str | None = None
        self.on_transfer: Callable[[float, float], None] | None = None
        self.link = link
        self.radio = radio
        self.devices: dict[str, simpy.Resource | GpuPool] = {
            "ue": simpy.Resource(env, capacity=ue_servers),
            "edge": edge,
            "edge_cpu": simpy.Resource(env, capacity=1 << 20),  # cheap checks: no contention
        }
        self.server = server  # language-model steps go through it when it batches them
        self._batching = server is not None and server.mode.continuous
        self.detection_probability = detection_probability
        self.detection_rng = detection_rng
        self.on_verdict = on_verdict
        self.observe = observe  # co-simulation: the faults a capture shows, from physics
        self.on_clear_check = on_clear_check  # a processed frame that showed no fault
        self.camera = camera
        self.admission = admission
        self.faults = sorted(faults, key=lambda f: f.time_s)
        self._future: deque[Fault] = deque(self.faults)  # not yet occurred
        self.pending: list[Fault] = []  # occurred, not yet detected
        self.cost_rng = cost_rng
        self.camera_rng = camera_rng
        self.edge_priority = edge_priority
        self.record_frames = record_frames
        self.on_detect = on_detect
        self.every_frame_faulty = every_frame_faulty
        self.frames: list[Frame] = []
        self.waiting: deque[Frame] = deque()
        self.in_flight = 0
        self._captured = 0
        self._dropped = 0
        self.processed = 0
        # the skip camera's captures as a sequence (see _run_camera_skip): the next one's
        # index and time (None: past the camera's stop), the jitter of each capture by index
        self._stop_s = math.inf
        self._next_index = 0
        self._next_s: float | None = None
        self._jitter_s: list[float] = []
        self._free: simpy.Event | None = None  # set while the camera waits for the pipeline
        self.captures_without_event = 0  # captures the skip camera counted in bulk

    @property
    def captured(self) -> int:
        """Captures taken so far (admitted or dropped)."""
        self._settle(self.env.now)
        return self._captured

    @property
    def dropped(self) -> int:
        """Captures dropped by the frame policy so far."""
        self._settle(self.env.now)
        return self._dropped

    def use_steps(self, scheme: str, steps: list[CostedStep]) -> None:
        """Switch the pipeline (frames admitted from now on use ``steps``)."""
        self.scheme = scheme
        self.groups = group_steps(steps)
        self._steps_plan = plan_groups(self.groups)

    # -- camera -----------------------------------------------------------------------
    def _captures(self, stop_s: float) -> Generator[tuple[float, list[Fault] | None], None, None]:
        """Capture times, each with the faults it shows (None: every pending fault)."""
        if self.camera.trigger == "fault":
            # an event-triggered camera: one frame per fault
            for fault in self.faults:
                if fault.time_s <= stop_s:
                    yield fault.time_s, [fault]
            return
        index = 0
        while True:
            tick = self.camera.first_capture_s + index * self.camera.period_s
            if tick > stop_s:
                return
            if self.camera.jitter_s > 0:
                tick += abs(self.camera_rng.normal(0.0, self.camera.jitter_s))
            yield tick, None
            index += 1

    def run_camera(self, stop_s: float) -> Generator[simpy.Event, object, None]:
        if self.camera.trigger == "fault":
            yield from self._run_camera_general(stop_s)
            return
        # under the skip policy without records, a capture the pipeline drops gets no event
        # at all (_run_camera_skip), with or without physics to observe
        if self.admission.frame_policy == "skip" and not self.record_frames:
            yield from self._run_camera_skip(stop_s)
            return
        if self.observe is not None:
            yield from self._run_camera_general(stop_s)
            return
        # the common case, a periodic camera without physics: the loop of _captures and
        # _run_camera_general inlined
        env = self.env
        camera = self.camera
        first_s, period_s, jitter_s = camera.first_capture_s, camera.period_s, camera.jitter_s
        normal = self.camera_rng.normal
        future = self._future
        index = 0
        while True:
            capture_s = first_s + index * period_s
            if capture_s > stop_s:
                return
            if jitter_s > 0:
                capture_s += abs(normal(0.0, jitter_s))
            if capture_s > env.now:
                yield env.timeout(capture_s - env.now)
            while future and future[0].time_s <= capture_s:
                self.pending.append(future.popleft())
            self._captured += 1
            frame = Frame(self.ue, index, env.now, list(self.pending))
            if self.record_frames:
                self.frames.append(frame)
            self._admit(frame)
            index += 1

    # -- the skip camera: no event for a capture the pipeline drops ---------------------------
    def _capture_s(self, index: int) -> float | None:
        """Capture ``index``'s time: its tick plus its own jitter draw (None past the stop).

        The jitter draws come from the camera stream in capture order, in chunks, so capture
        ``k`` gets the ``k``-th draw whether or not an event was scheduled for it (a chunk of
        ``Generator.normal`` gives the same values as as many single draws)."""
        camera = self.camera
        tick = camera.first_capture_s + index * camera.period_s
        if tick > self._stop_s:
            return None
        if camera.jitter_s > 0:
            jitter = self._jitter_s
            while index >= len(jitter):
                chunk = self.camera_rng.normal(0.0, camera.jitter_s, size=_JITTER_CHUNK)
                jitter.extend(np.abs(chunk).tolist())
            tick += jitter[index]
        return tick

    def _settle(self, now_s: float) -> None:
        """While the camera waits for the pipeline, count the captures up to ``now_s`` as
        taken and dropped, and let the faults they would have shown become pending.

        A capture is taken at its time or, if an earlier capture is later (jitter), right
        after that one: the captures up to ``now_s`` are those before the first one later
        than ``now_s``. Faults become pending up to the latest of them, as capture by capture.
        """
        if self._free is None or self._next_s is None or self._next_s > now_s:
            return
        camera = self.camera
        index, latest_s = self._next_index, self._next_s
        if camera.jitter_s > 0:
            capture_s: float | None = latest_s
            while capture_s is not None and capture_s <= now_s:
                latest_s = max(latest_s, capture_s)
                index += 1
                capture_s = self._capture_s(index)
        else:
            # ticks grow with the index: the last one at or before now and the stop, found
            # from an estimate and checked with the same expression as _capture_s
            first_s, period_s = camera.first_capture_s, camera.period_s
            bound_s = min(now_s, self._stop_s)
            last = max(index, math.floor((bound_s - first_s) / period_s))
            while last > index and first_s + last * period_s > bound_s:
                last -= 1
            while first_s + (last + 1) * period_s <= bound_s:
                last += 1
            latest_s = first_s + last * period_s
            index = last + 1
            capture_s = self._capture_s(index)
        skipped = index - self._next_index
        self._captured += skipped
        self._dropped += skipped
        self.captures_without_event += skipped
        self._next_index, self._next_s = index, capture_s
        future = self._future
        while future and future[0].time_s <= latest_s:
            self.pending.append(future.popleft())

    def _run_camera_skip(self, stop_s: float) -> Generator[simpy.Event, object, None]:
        """The periodic camera under the skip policy, without frame records.

        Every capture while the pipeline is full is dropped, so the camera waits for a
        frame to finish instead of waking at each capture, and :meth:`_settle` counts the
        captures it slept through: the same captures, drops, frames and pending faults as
        one event per capture (the capture times and the jitter draws do not depend on
        which captures get an event). With physics to observe (the co-simulation), an
        admitted capture is observed as in :meth:`_run_camera_general`; a dropped one never
        was.

        Only the order of simultaneous events can differ from one event per capture, and
        only at exact ties: a capture at the very instant its UE's frame finishes is
        dropped (as when the frame's last event is created at that instant, e.g. the end of
        a transfer; a compute step's timeout created before the capture's could have let it
        in), and the capture after a wait has its event created when the frame finished
        instead of one period earlier, so among events at that capture's instant it comes
        after those created in between (e.g. another UE's capture at the same instant,
        with the same camera phase).
        """
        env = self.env
        max_in_flight = self.admission.max_in_flight
        future = self._future
        self._stop_s = stop_s
        self._next_index = 0
        self._next_s = self._capture_s(0)
        while self._next_s is not None:
            capture_s = self._next_s
            if capture_s > env.now:
                if self.in_flight >= max_in_flight:
                    self._free = env.event()
                    yield self._free
                    self._settle(env.now)
                    self._free = None
                    continue
                yield env.timeout(capture_s - env.now)
            admitted = self.in_flight < max_in_flight
            shown = self.observe(env.now) if admitted and self.observe is not None else None
            while future and future[0].time_s <= capture_s:
                self.pending.append(future.popleft())
            self._captured += 1
            if not admitted:
                self._dropped += 1
            else:
                faults = list(self.pending) if shown is None else self._shown_with(shown)
                self._start(Frame(self.ue, self._next_index, env.now, faults))
            self._next_index += 1
            self._next_s = self._capture_s(self._next_index)

    def _run_camera_general(self, stop_s: float) -> Generator[simpy.Event, object, None]:
        env = self.env
        for index, (capture_s, shown) in enumerate(self._captures(stop_s)):
            if capture_s > env.now:
                yield env.timeout(capture_s - env.now)
            if self.observe is not None:
                # a capture the pipeline will skip is never looked at
                skipped = (
                    self.in_flight >= self.admission.max_in_flight
                    and self.admission.frame_policy == "skip"
                )
                shown = [] if skipped else self.observe(env.now)
            while self._future and self._future[0].time_s <= capture_s:
                self.pending.append(self._future.popleft())
            if shown is not None:
                shown = self._shown_with(shown)
            frame = Frame(self.ue, index, env.now, list(self.pending) if shown is None else shown)
            self._captured += 1
            if self.record_frames:
                self.frames.append(frame)
            self._admit(frame)

    def _shown_with(self, shown: list[Fault]) -> list[Fault]:
        """What a triggered or observed frame shows: ``shown``, after any earlier pending
        fault whose own frame was dropped, so a busy pipeline delays detection instead of
        losing faults."""
        return [f for f in self.pending if f.claimed_by is None and f not in shown] + shown

    # -- admission ----------------------------------------------------------------------
    def _admit(self, frame: Frame) -> None:
        policy = self.admission.frame_policy
        if self.in_flight < self.admission.max_in_flight:
            self._start(frame)
        elif policy == "skip":
            self._drop(frame)
        elif policy == "latest":
            while self.waiting:
                self._drop(self.waiting.popleft())
            self.waiting.append(frame)
        elif len(self.waiting) < self.admission.queue_capacity:
            self.waiting.append(frame)
        else:
            self._drop(frame)

    def _drop(self, frame: Frame) -> None:
        frame.dropped = True
        self._dropped += 1

    def _start(self, frame: Frame) -> None:
        self.in_flight += 1
        frame.admitted_s = self.env.now
        for fault in frame.faults:
            if fault.claimed_by is None:
                fault.claimed_by = frame
        self.env.process(self._process(frame))

    # -- one frame ------------------------------------------------------------------------
    def _process(self, frame: Frame) -> Generator[simpy.Event, object, None]:
        env = self.env
        shows_fault = frame.shows_fault or self.every_frame_faulty
        # a frame that shows no fault and is not recorded is reachable from nowhere, so its
        # step records would be built for nobody
        keep = self.record_frames or bool(frame.faults)
        frame.scheme = self.scheme
        # the steps in force when the frame was admitted
        for group, always, items, always_items, head_on_fault in self._steps_plan:
            if head_on_fault and frame.flagged is None and frame.faults:
                shows_fault = self._check(frame)
            if shows_fault:
                steps, step_items = group, items
            else:
                steps, step_items = always, always_items
            if not steps:
                continue
            first = steps[0].step
            if first.is_transfer:
                yield from self._transfer(frame, steps[0], keep)
                continue
            location = first.location
            if self._batching and location == "edge" and batches_group(self.server, step_items):
                priority = 0 if (self.edge_priority and frame.claims_motion_fault) else 1
                yield from serve_group(self, frame, step_items, keep, priority)
                continue
            device = self.devices[location]
            request_s = env.now
            if location == "edge":
                priority = 0 if (self.edge_priority and frame.claims_motion_fault) else 1
                grant = device.request(gpus=steps[0].gpus, priority=priority)
            else:
                grant = device.request()
            with grant:
                yield grant
                for costed, stage, fixed_s, on_fault in step_items:
                    if on_fault and frame.flagged is None and frame.faults:
                        # the check's verdict comes between the always and on-fault stages,
                        # inside the same hold of the device
                        shows_fault = self._check(frame)
                        if not shows_fault:
                            break
                    start_s = env.now
                    yield env.timeout(
                        fixed_s if fixed_s is not None else float(costed.cost.sample(self.cost_rng))
                    )
                    if keep:
                        frame.steps.append(
                            StageRecord(
                                frame=frame.index,
                                stage=stage,
                                location=location,
                                resource=location,
                                request_s=request_s,
                                start_s=start_s,
                                end_s=env.now,
                                payload_bytes=None,
                                representation=None,
                                ue=self.ue,
                            )
                        )
                    request_s = env.now
        self._finish(frame)

    def _transfer(
        self, frame: Frame, costed: Any, keep: bool
    ) -> Generator[simpy.Event, object, None]:
        """One uplink step of ``frame``: the link's transfer, recorded when ``keep``."""
        record = yield from self.link.transfer(self.radio, costed.payload_bytes or 0)
        if self.on_transfer is not None and record.end_s > record.request_s:
            self.on_transfer(record.payload_bytes, record.end_s - record.request_s)
        if keep:
            frame.steps.append(
                StageRecord(
                    frame=frame.index,
                    stage=costed.step.stage,
                    location="uplink",
                    resource=self.link.name,
                    request_s=record.request_s,
                    start_s=record.start_s,
                    end_s=record.end_s,
                    payload_bytes=costed.payload_bytes,
                    representation=costed.representation,
                    ue=self.ue,
                )
            )

    def _finish(self, frame: Frame) -> None:
        """A frame left the pipeline: free the camera, judge it, start the next one."""
        frame.done_s = self.env.now
        self.processed += 1
        self.in_flight -= 1
        if self._free is not None and not self._free.triggered:
            self._free.succeed()  # the skip camera waits for this
        if frame.faults and frame.flagged is None:
            self._check(frame)
        elif not frame.faults and self.on_clear_check is not None:
            self.on_clear_check(frame)  # e.g. the FDR cell's false-alarm draw
        if frame.flagged:
            self._detect(frame)
        if self.waiting:
            self._start(self.waiting.popleft())

    def _check(self, frame: Frame) -> bool:
        """The frame's check: each fault it shows is flagged with its detection probability
        (a missed fault stays pending, so a later frame shows it again)."""
        flagged = []
        for fault in frame.faults:
            if fault.frame is not None or fault.verdict_s is not None:
                continue  # an earlier frame already flagged it
            p = 1.0 if self.detection_probability is None else self.detection_probability(fault)
            if p >= 1.0 or (self.detection_rng is not None and self.detection_rng.random() < p):
                fault.verdict_s = self.env.now
                flagged.append(fault)
                if self.on_verdict is not None:
                    self.on_verdict(fault)
            else:
                fault.missed_checks += 1
                if fault.claimed_by is frame:
                    fault.claimed_by = None
        frame.flagged = flagged
        return bool(flagged)

    def add_fault(self, fault: Fault) -> None:
        """A fault that appears now (e.g. left by a failed recovery)."""
        self._settle(self.env.now)  # the faults of earlier captures become pending first
        self.faults.append(fault)
        self.pending.append(fault)

    def _detect(self, frame: Frame) -> None:
        for fault in frame.flagged or ():
            if fault.frame is None:
                fault.frame = frame
                if self.on_detect is not None:
                    self.on_detect(fault)
        self.pending = [f for f in self.pending if f.frame is None]
