"""Sec. IV-C in one place: what each detection scheme sends and computes, and where to run it.

- :mod:`~gocfdr_des.offloading.payloads`: the byte size of every uplinked representation;
- :mod:`~gocfdr_des.offloading.scheme_costs`: each scheme step's cost at a bandwidth, the
  uplink time of a scheme included (:class:`DetectionModel`);
- :mod:`~gocfdr_des.offloading.latency`: the closed-form detection latency of a scheme;
- :mod:`~gocfdr_des.offloading.thresholds`: the thresholds B1/B2;
- :mod:`~gocfdr_des.offloading.algorithm1`: Algorithm 1 (local / hybrid / edge).
"""

from __future__ import annotations

from gocfdr_des.offloading.algorithm1 import Decision, OffloadPolicy
from gocfdr_des.offloading.latency import detection_breakdown_s, detection_latency_s
from gocfdr_des.offloading.payloads import Payloads, payloads
from gocfdr_des.offloading.scheme_costs import CostedStep, DetectionModel
from gocfdr_des.offloading.thresholds import Crossing, Thresholds, offloading_thresholds

__all__ = [
    "CostedStep",
    "Crossing",
    "Decision",
    "DetectionModel",
    "OffloadPolicy",
    "Payloads",
    "Thresholds",
    "detection_breakdown_s",
    "detection_latency_s",
    "offloading_thresholds",
    "payloads",
]
