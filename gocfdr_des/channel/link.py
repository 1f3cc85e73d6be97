"""A radio link as a SimPy object that owns its transfers and their queue.

Modelled on SimPy's ``Cable`` example: senders call :meth:`Link.transfer` and wait on the
returned process; the link serialises transfers (one at a time, FIFO), so queueing at the
radio is the link's business, not the sender's.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass

import simpy

from gocfdr_des.channel.budget import LinkBudget


@dataclass(frozen=True)
class TransferRecord:
    """One finished transfer: queued at ``request_s``, on air from ``start_s`` to ``end_s``."""

    payload_bytes: float
    request_s: float
    start_s: float
    end_s: float


class Link:
    """A link of fixed bandwidth at its mean SNR (the paper's static channel, Sec. III-D)."""

    def __init__(self, env: simpy.Environment, budget: LinkBudget, bandwidth_hz: float, name: str):
        self.env = env
        self.name = name
        self.budget = budget
        self.bandwidth_hz = bandwidth_hz
        self.rate_bps = budget.rate_bps(bandwidth_hz)
        self._channel = simpy.Resource(env, capacity=1)

    def airtime_s(self, payload_bytes: float) -> float:
        return payload_bytes * 8.0 / self.rate_bps

    def transfer(self, payload_bytes: float) -> Generator[simpy.Event, object, TransferRecord]:
        """SimPy process body: queue for the channel, then occupy it for the airtime."""
        request_s = self.env.now
        with self._channel.request() as grant:
            yield grant
            start_s = self.env.now
            yield self.env.timeout(self.airtime_s(payload_bytes))
        return TransferRecord(payload_bytes, request_s, start_s, self.env.now)
