"""Online adaptive offloading: Algorithm 1 run over decision windows (paper Sec. IV-C).

Every ``window`` a controller picks the scheme for one fault level (``local_*`` below the
threshold, ``edge`` above it) from a bandwidth estimate: an EWMA of the throughput of the
UE's recent transfers (data and a small status probe sent each window), turned into a
bandwidth by inverting the UE's average rate ``R(B)`` (Shannon at the mean SNR, or the
ergodic rate under block fading). The thresholds are those of one link with the whole
band, so in a cell the estimate (the UE's share) and the oracle (the whole band) differ by
the sharing; the shipped online examples have one UE. The oracle
policy decides from the true bandwidth at the same instants; ``fixed`` policies never
switch. All policies see the same faults, fading and bandwidth profile (common random
numbers), so their latency differences are paired.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Generator
from dataclasses import dataclass, field

import simpy
from scipy.optimize import brentq

from gocfdr_des.channel.shared_link import Radio
from gocfdr_des.offloading.scheme_costs import DetectionModel
from gocfdr_des.offloading.thresholds import offloading_thresholds
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.sim.cell import CellRun, build_cell

POLICIES = ("adaptive", "oracle", "fixed_local", "fixed_edge")


def bandwidth_for_rate_hz(radio: Radio, rate_bps: float) -> float:
    """The bandwidth at which ``radio`` would reach ``rate_bps`` on average: the Shannon
    rate of its mean SNR for a static radio, the ergodic rate under block fading."""
    fading = radio.budget.fading
    snr_1hz = radio.snr_1hz_linear * fading.mean
    ceiling = snr_1hz * math.log2(math.e)  # R(B) -> S/N0 log2 e as B -> infinity
    if rate_bps >= ceiling * (1 - 1e-9):
        return math.inf

    def gap(log_b: float) -> float:
        b = 10.0**log_b
        if radio.gains is not None:
            return b * fading.ergodic_spectral_efficiency(snr_1hz / b) - rate_bps
        return b * math.log1p(snr_1hz / b) / math.log(2.0) - rate_bps

    return 10.0 ** brentq(gap, -3.0, 15.0, xtol=1e-10)


@dataclass
class EwmaEstimator:
    alpha: float
    value: float | None = None

    def update(self, sample: float) -> None:
        self.value = (
            sample if self.value is None else (self.alpha * sample + (1 - self.alpha) * self.value)
        )


@dataclass
class WindowRecord:
    time_s: float
    true_bandwidth_hz: float
    estimated_bandwidth_hz: float | None
    scheme: str


@dataclass
class OnlineRun:
    cell: CellRun
    policy: str
    windows: list[WindowRecord] = field(default_factory=list)

    @property
    def switches(self) -> int:
        schemes = [w.scheme for w in self.windows]
        return sum(a != b for a, b in itertools.pairwise(schemes))


def run_online(spec: ScenarioSpec, policy: str, replication: int) -> OnlineRun:
    """One replication of one policy (``adaptive``, ``oracle``, ``fixed_local``, ``fixed_edge``)."""
    online = spec.online
    assert online is not None
    local = "local_motion" if online.fault_level == "motion" else "local_task"
    thresholds = offloading_thresholds(spec)
    threshold_hz = thresholds.b1_hz if online.fault_level == "motion" else thresholds.b2_hz
    model = DetectionModel(spec)
    steps = {scheme: model.costed_steps(scheme) for scheme in (local, "edge")}
    start = "edge" if online.initial == "edge" else local
    if policy == "fixed_local":
        start = local
    elif policy == "fixed_edge":
        start = "edge"
    cell = build_cell(spec, start, replication, record_frames=False)
    result = OnlineRun(cell, policy)
    profile = cell.link.bandwidth
    estimators = [EwmaEstimator(online.ewma_alpha) for _ in cell.ues]
    for pipeline, estimator in zip(cell.ues, estimators, strict=True):
        pipeline.use_steps(start, steps[start])

        def observe(payload_bytes: float, seconds: float, p=pipeline, e=estimator) -> None:
            e.update(bandwidth_for_rate_hz(p.radio, payload_bytes * 8 / seconds))

        pipeline.on_transfer = observe

    def probe(pipeline, estimator) -> Generator[simpy.Event, object, None]:
        record = yield from cell.link.transfer(pipeline.radio, online.probe_bytes)
        seconds = record.end_s - record.request_s
        if seconds > 0:
            estimator.update(
                bandwidth_for_rate_hz(pipeline.radio, online.probe_bytes * 8 / seconds)
            )

    def controller() -> Generator[simpy.Event, object, None]:
        env = cell.env
        while env.now <= cell.stop_s:
            true_hz = profile.value_at(env.now)
            estimate = estimators[0].value
            for pipeline, estimator in zip(cell.ues, estimators, strict=True):
                if policy == "oracle":
                    basis = true_hz
                elif policy == "adaptive":
                    basis = estimator.value
                else:
                    basis = None
                if basis is not None:
                    scheme = "edge" if basis > threshold_hz else local
                    if scheme != pipeline.scheme:
                        pipeline.use_steps(scheme, steps[scheme])
                env.process(probe(pipeline, estimator))
            result.windows.append(WindowRecord(env.now, true_hz, estimate, cell.ues[0].scheme))
            yield env.timeout(online.window_s)

    cell.env.process(controller())
    cell.run()
    return result
