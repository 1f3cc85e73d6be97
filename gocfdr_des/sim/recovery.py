"""The recovery protocol shared by the FDR DES and the co-simulation (paper Sec. III-E).

After a verdict the stop command goes down the downlink (:meth:`RecoveryProtocol.stop`).
Once the flagging frame is done, an attempt (:meth:`RecoveryProtocol.recover`) runs
inference rounds on the edge GPU pool at :data:`RECOVERY_PRIORITY` (ahead of the checks),
verifies each round's proposal in the digital twin (GoC motion-level) until one verifies,
sends the command down the downlink and executes it. How a plan is proposed, verified and
executed is a :class:`RecoveryStrategy`: modelled durations and probabilities in the DES
(:mod:`gocfdr_des.sim.fdr`), physics, planners and the twin in the co-simulation. A fault
that persists after the execution is the strategy's to re-open, and later checks must
detect it again.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import simpy

from gocfdr_des.channel.shared_link import Radio, SharedLink
from gocfdr_des.frameworks.plan import RecoveryPlan
from gocfdr_des.frameworks.serving import CallCost
from gocfdr_des.results.records import StageRecord
from gocfdr_des.sim.edge_server import EdgeServer
from gocfdr_des.vocabulary import RECOVERY_PRIORITY


class RoundTally(Protocol):
    """What counts an attempt's inference rounds (a fault outcome, an episode timeline)."""

    rounds: int


@dataclass
class Attempt:
    """One recovery attempt of one fault at UE ``ue``; its stage records go to ``records``."""

    ue: int
    frame: int  # the flagging frame's index, for the stage records (-1: none)
    tally: RoundTally
    records: list[StageRecord] = field(default_factory=list)
    verified: bool = False


@dataclass(frozen=True)
class Verdict:
    """The digital twin's answer on one proposal (``feedback`` for the next round)."""

    ok: bool
    feedback: str | None = None


class RecoveryStrategy(Protocol):
    """What differs between the DES and the co-simulation in one recovery attempt."""

    def prepare(self, attempt: Attempt) -> Generator[simpy.Event, object, None]:
        """Before the first round (e.g. wait for the robot to stop)."""
        ...

    def propose(
        self, protocol: RecoveryProtocol, attempt: Attempt
    ) -> Generator[simpy.Event, object, bool]:
        """After a round's inference: the proposal; returns whether the twin can verify it."""
        ...

    def verify(
        self, attempt: Attempt, duration_s: float
    ) -> Generator[simpy.Event, object, Verdict]:
        """The twin's verification of the latest proposal, taking ``duration_s``."""
        ...

    def command_bytes(self, attempt: Attempt) -> int:
        """After the rounds: the size of the command sent down the downlink."""
        ...

    def execute(self, attempt: Attempt) -> Generator[simpy.Event, object, None]:
        """The command has arrived: execute it (and resolve or re-open the fault)."""
        ...


def send_downlink(
    downlink: SharedLink,
    radio: Radio,
    size_bytes: int,
    *,
    stage: str,
    representation: str,
    frame: int,
    ue: int,
) -> Generator[simpy.Event, object, StageRecord]:
    """A command of ``size_bytes`` down the downlink, as the stage record of its transfer."""
    record = yield from downlink.transfer(radio, size_bytes)
    return StageRecord(
        frame=frame,
        stage=stage,
        location="downlink",
        resource="downlink",
        request_s=record.request_s,
        start_s=record.start_s,
        end_s=record.end_s,
        payload_bytes=size_bytes,
        representation=representation,
        ue=ue,
    )


def send_stop(
    downlink: SharedLink, radio: Radio, stop_bytes: int, ue: int
) -> Generator[simpy.Event, object, StageRecord]:
    """The emergency-stop command down the downlink, as the stage record of its transfer."""
    return (
        yield from send_downlink(
            downlink,
            radio,
            stop_bytes,
            stage="stop_command",
            representation="stop_command",
            frame=-1,
            ue=ue,
        )
    )


def execution_record(
    ue: int, frame: int, resource: str, start_s: float, end_s: float
) -> StageRecord:
    """The stage record of a recovery motion of UE ``ue``'s robot."""
    return StageRecord(
        frame=frame,
        stage="execution",
        location="robot",
        resource=resource,
        request_s=start_s,
        start_s=start_s,
        end_s=end_s,
        payload_bytes=None,
        representation=None,
        ue=ue,
    )


@dataclass
class RecoveryProtocol:
    """The recovery of one cell: its edge server, its downlink and a radio per UE."""

    env: simpy.Environment
    plan: RecoveryPlan
    server: EdgeServer
    downlink: SharedLink
    down_radios: list[Radio]
    stop_bytes: int
    rng: np.random.Generator  # the inference times

    def stop(self, ue: int) -> Generator[simpy.Event, object, StageRecord]:
        """The stop command to UE ``ue``."""
        return (yield from send_stop(self.downlink, self.down_radios[ue], self.stop_bytes, ue))

    def call(
        self,
        cost: CallCost,
        stage: str,
        attempt: Attempt,
        rng: np.random.Generator | None = None,
    ) -> Generator[simpy.Event, object, None]:
        """One inference request of the attempt, at recovery priority; its time drawn from
        ``rng`` (default: the protocol's stream of inference times)."""
        request_s, start_s = yield from self.server.serve(
            cost, self.rng if rng is None else rng, RECOVERY_PRIORITY
        )
        attempt.records.append(
            StageRecord(
                frame=attempt.frame,
                stage=stage,
                location="api" if cost.remote else "edge",
                resource=cost.call.model,
                request_s=request_s,
                start_s=start_s,
                end_s=self.env.now,
                payload_bytes=None,
                representation=cost.call.model,
                ue=attempt.ue,
            )
        )

    def recover(
        self, strategy: RecoveryStrategy, attempt: Attempt
    ) -> Generator[simpy.Event, object, None]:
        """One attempt: rounds and verification, the command downlink, the execution."""
        env, plan = self.env, self.plan
        yield from strategy.prepare(attempt)
        for cost in plan.rounds:
            attempt.tally.rounds += 1
            yield from self.call(cost, "inference", attempt)
            verifiable = yield from strategy.propose(self, attempt)
            if not plan.verify or not verifiable:
                break
            start_s = env.now
            verdict = yield from strategy.verify(attempt, plan.verification_s)
            attempt.records.append(
                StageRecord(
                    frame=attempt.frame,
                    stage="dt_verification",
                    location="edge",
                    resource="digital_twin",
                    request_s=start_s,
                    start_s=start_s,
                    end_s=env.now,
                    payload_bytes=None,
                    representation=verdict.feedback,
                    ue=attempt.ue,
                )
            )
            if verdict.ok:
                attempt.verified = True
                break
        command = yield from send_downlink(
            self.downlink,
            self.down_radios[attempt.ue],
            strategy.command_bytes(attempt),
            stage="downlink",
            representation="recovery_command",
            frame=attempt.frame,
            ue=attempt.ue,
        )
        attempt.records.append(command)
        yield from strategy.execute(attempt)
