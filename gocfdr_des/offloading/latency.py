"""Closed-form fault-detection latency of the three schemes (paper Sec. IV-C).

``t_local(task)   = t_sg_local + Psi_sg / (B log2(1 + SNR))``
``t_local(motion) = t_sg_local + t_dt_local + Psi_ep / (B log2(1 + SNR))``
``t_edge          = Psi_full / (B log2(1 + SNR)) + t_sg_edge + t_dt_edge``

with ``t_sg`` = segmentation + back-projection + 3D-SG extraction and ``t_dt`` = edge-point
extraction (Table II). The fault is assumed to coincide with a capture and to find the
pipeline idle; the DES adds frame phase and busy pipelines on top.
"""

from __future__ import annotations

from gocfdr_des.offloading.scheme_costs import DetectionModel
from gocfdr_des.scenario.schema import ScenarioSpec


def detection_breakdown_s(
    spec: ScenarioSpec, scheme: str, bandwidth_hz: float | None = None
) -> dict[str, float]:
    """Per-stage seconds of the frame that shows the fault (uplink under key ``uplink``)."""
    model = DetectionModel(spec, bandwidth_hz)
    return {c.step.stage: c.duration_s for c in model.costed_steps(scheme)}


def model_latency_s(model: DetectionModel, scheme: str, bandwidth_hz: float) -> float:
    """End-to-end latency of ``scheme`` at ``bandwidth_hz`` from an existing model."""
    return sum(c.duration_s for c in model.costed_steps(scheme, bandwidth_hz))


def detection_latency_s(
    spec: ScenarioSpec, scheme: str, bandwidth_hz: float | None = None
) -> float:
    """End-to-end detection latency of ``scheme`` at ``bandwidth_hz`` (Sec. IV-C)."""
    model = DetectionModel(spec, bandwidth_hz)
    return model_latency_s(model, scheme, model.bandwidth_hz)


def latency_curve_s(spec: ScenarioSpec, scheme: str, bandwidths_hz: list[float]) -> list[float]:
    """:func:`detection_latency_s` over many bandwidths, reusing one model."""
    model = DetectionModel(spec)
    return [model_latency_s(model, scheme, b) for b in bandwidths_hz]
