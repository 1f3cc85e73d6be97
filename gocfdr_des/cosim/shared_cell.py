"""Where one cell of a factory co-simulation runs: the factory's SimPy clock and network
(shared uplink, downlink and edge server) and the cell's UE index in that network."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import simpy

    from gocfdr_des.sim.wiring import Network


@dataclass(frozen=True)
class SharedCell:
    """A factory cell's place: the shared clock and network, and its own UE."""

    env: simpy.Environment
    network: Network
    ue: int
