"""The detection model of one scenario point: what each step of a scheme costs.

Answers questions only (how long does this stage take, how many bytes does this step
carry, what is the uplink rate); the SimPy processes in :mod:`gocfdr_des.sim` decide when.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from gocfdr_des.channel.budget import link_budget
from gocfdr_des.offloading.payloads import Payloads, payloads
from gocfdr_des.scenario.base import cost_distribution, cost_mean_s
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.vocabulary import SCHEMES, Step


@dataclass(frozen=True)
class CostedStep:
    """A scheme step with its mean duration, its cost distribution (compute steps) and, for
    transfers, its payload. ``duration_s`` of a transfer is its mean-SNR airtime."""

    step: Step
    duration_s: float
    payload_bytes: int | None
    representation: str | None
    cost: object | None = None  # a gocfdr_des.dists distribution for compute steps
    gpus: int = 1  # edge GPUs the step holds (a tensor-parallel inference takes several)
    # a language-model step's request (a gocfdr_des.frameworks.serving.CallCost), which a
    # batching edge server steps with the other requests of its model
    call: object | None = None


class DetectionModel:
    """Costs of every scheme of one scenario point at one bandwidth."""

    def __init__(self, spec: ScenarioSpec, bandwidth_hz: float | None = None):
        self.spec = spec
        self.bandwidth_hz = bandwidth_hz or spec.channel.uplink.bandwidth_hz
        self.uplink = link_budget(spec.channel.uplink)

    @cached_property
    def payloads(self) -> Payloads:
        return payloads(self.spec)

    def representation_name(self, payload_key: str) -> str:
        """Name of the uplinked representation (``raw`` resolves to rgbd / point_cloud)."""
        return self.payloads.edge_input if payload_key == "raw" else payload_key

    def _device(self, location: str):
        return self.spec.hardware.ue if location == "ue" else self.spec.hardware.edge

    def stage_cost_s(self, location: str, stage: str) -> float:
        """Mean cost of ``stage`` at ``location`` (the profiled value for fixed costs)."""
        return cost_mean_s(self._device(location).stages_s[stage])

    def stage_distribution(self, location: str, stage: str) -> object:
        return cost_distribution(self._device(location).stages_s[stage])

    def costed_steps(self, scheme: str, bandwidth_hz: float | None = None) -> list[CostedStep]:
        bandwidth_hz = bandwidth_hz or self.bandwidth_hz
        out = []
        for step in SCHEMES[scheme]:
            if step.is_transfer:
                assert step.payload is not None
                size = self.payloads.of(step.payload)
                duration = self.uplink.transfer_time_s(size, bandwidth_hz)
                out.append(CostedStep(step, duration, size, self.representation_name(step.payload)))
            else:
                out.append(
                    CostedStep(
                        step,
                        self.stage_cost_s(step.location, step.stage),
                        None,
                        None,
                        self.stage_distribution(step.location, step.stage),
                    )
                )
        return out
