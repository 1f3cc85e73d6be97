"""False alarms of GoC's measured fault checks, and what they cost (paper Sec. III-E).

With measured detection (``fdr.detection.from_accuracy``), each processed frame that shows
no fault raises a false alarm with the check's measured false-alarm probability, drawn from
the stream ``rep r / ue u / false_alarm`` (so no other draw changes). A false alarm acts as
the real system would act on it: the verdict stops the robot (the stop command on the
downlink), the recovery model is asked for a plan (the first recovery round, on the edge
GPUs at recovery priority), finds the scene as planned and answers with a resume command
(the stop command's size, on the downlink). The robot stands from the verdict until the
resume command arrives; that time is each alarm's ``halt_s``. The on-fault uplink (the edge
points of a motion-level check) and a digital-twin verification are not charged: a plan
that changes nothing has nothing to verify.

The response holds the downlink and the edge GPUs, which a real fault needs too,
so concurrent faults of the cell queue behind it.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass, field

import numpy as np
import simpy

from gocfdr_des.frameworks.serving import CallCost
from gocfdr_des.results.records import StageRecord
from gocfdr_des.sim.frames import Frame
from gocfdr_des.sim.recovery import Attempt, RecoveryProtocol, send_downlink

__all__ = ["FalseAlarmTally", "respond_to_false_alarm"]


@dataclass
class _NoRounds:
    """A false alarm's attempt counts no recovery rounds of any fault."""

    rounds: int = 0


@dataclass
class FalseAlarmTally:
    """Fault-free checks, their false alarms and each alarm's halt, per UE.

    ``protocol`` (None: counted only) runs each alarm's response, its inference time drawn
    from ``inference_rng`` (a stream of its own, so the real faults' draws do not change);
    its records go to ``records`` (the cell's background stage records)."""

    probability: float
    rngs: list[np.random.Generator]
    protocol: RecoveryProtocol | None = None
    inference_rng: np.random.Generator | None = None
    records: list[StageRecord] = field(default_factory=list)
    checks: list[int] = field(default_factory=list)  # fault-free checks per UE
    alarms: list[int] = field(default_factory=list)  # false alarms per UE
    halt_s: list[float] = field(default_factory=list)  # robot standing, summed per UE

    def hook(self, ue: int) -> Callable[[Frame], None]:
        """The pipeline's ``on_clear_check`` of UE ``ue``."""
        self.checks.append(0)
        self.alarms.append(0)
        self.halt_s.append(0.0)

        def clear_check(frame: Frame) -> None:
            self.checks[ue] += 1
            if self.rngs[ue].random() < self.probability:
                self.alarms[ue] += 1
                if self.protocol is not None:
                    self.protocol.env.process(self._respond(ue, frame))

        return clear_check

    def _respond(self, ue: int, frame: Frame) -> Generator[simpy.Event, object, None]:
        """Stop, ask the recovery model, resume (see the module docstring)."""
        protocol, rng = self.protocol, self.inference_rng
        assert protocol is not None and rng is not None
        start_s = protocol.env.now
        records = yield from respond_to_false_alarm(protocol, ue, frame.index, rng)
        self.halt_s[ue] += protocol.env.now - start_s
        self.records.extend(records)


def respond_to_false_alarm(
    protocol: RecoveryProtocol,
    ue: int,
    frame_index: int,
    rng: np.random.Generator,
    on_stopped: Callable[[], None] | None = None,
    first_round: CallCost | None = None,
) -> Generator[simpy.Event, object, list[StageRecord]]:
    """A false alarm's response: the stop command on the downlink (``on_stopped`` runs
    when it arrives), the recovery model's first round (``first_round``, default the
    protocol's; inference time from ``rng``), the resume command (the stop command's
    size); returns the three stages' records."""
    stop = yield from protocol.stop(ue)
    if on_stopped is not None:
        on_stopped()
    attempt = Attempt(ue=ue, frame=frame_index, tally=_NoRounds())
    call = protocol.plan.rounds[0] if first_round is None else first_round
    yield from protocol.call(call, "false_alarm_inference", attempt, rng)
    resume = yield from send_downlink(
        protocol.downlink,
        protocol.down_radios[ue],
        protocol.stop_bytes,
        stage="false_alarm_resume",
        representation="resume_command",
        frame=frame_index,
        ue=ue,
    )
    return [stop, *attempt.records, resume]
