"""Roofline projection of perception stage times to hardware that is not here.

For a stage with counted work ``F`` FLOPs and ``B`` bytes moved (:mod:`.flops`) and ``n``
dispatched operators, on a card with peak ``P`` FLOP/s, memory bandwidth ``W`` bytes/s and
per-operator overhead ``o`` s (kernel launch / dispatch):

    t = max(F / (P x e_compute), B / (W x e_memory)) + n x o

(Williams, Waterman and Patterson, "Roofline", CACM 52(4), 2009, plus a launch term).

Calibration by kernel class (:func:`calibrate_by_kernel_class`, the default of
:func:`~gocfdr_des.perception.projection.project_profile`): one measured time per stage fixes
one efficiency, so the stage's kind of kernel says which:

- ``network`` (torch stages, counted by the FLOP counter: convolutions and matrix
  products): compute bound, ``e_compute = (F / P) / (t - n o)``;
- ``array`` (NumPy stages with stated counts: gathers, sorts, reductions over arrays):
  memory bound, ``e_memory = (B / W) / (t - n o)`` with ``B`` the bytes the stage reads and
  writes.

The other roof is taken at its peak (efficiency 1): it limits the stage on a target only
where that roof alone is slower than the calibrated one. A stage's projected time then
scales with the ratio of its own roof: ``(t - n o) x P / P'`` for a network stage,
``(t - n o) x W / W'`` for an array stage (plus ``n o'``).

Calibration by roof fraction (:func:`calibrate`, ``--efficiency roof-fraction``; every
projected profile's ``projection.json`` names the model that made it): the roofline time
``max(F / P, B / W)`` over the measured time less the overhead is the fraction of the roof
the stage attains; both efficiencies are set to it, ``e_compute = e_memory = a``.

Assumption (stated in every projected profile): a stage attains the same efficiency on the
target as on the measured device, and pays the target card's per-operator overhead for
each operator it dispatched here. Real accelerators usually attain a smaller fraction on
tiny kernels and a larger one on big convolutions, so the projection is a first-order
estimate, not a measurement; cards and efficiencies can be overridden. How far it is off
for a network of known cost is tabulated against published timings by
:mod:`.projection_validation`.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from gocfdr_des.compute.cards import hardware_card
from gocfdr_des.errors import ScenarioError
from gocfdr_des.perception.flops import StageCount, is_network_count

#: the kinds of kernel a stage is made of, and the roof its measured time calibrates
NETWORK_KERNELS = "network"
ARRAY_KERNELS = "array"
KERNEL_CLASS_ROOF: dict[str, str] = {NETWORK_KERNELS: "compute", ARRAY_KERNELS: "memory"}
KERNEL_CLASS_NOTES: dict[str, str] = {
    NETWORK_KERNELS: "torch stage (convolutions, matrix products; FLOPs counted by "
    "torch.utils.flop_counter): compute bound, e_compute from its own measured time, "
    "memory roof at 100 %",
    ARRAY_KERNELS: "NumPy stage (array gathers, sorts, reductions; stated counts): memory "
    "bound, e_memory from its own measured time and the bytes it reads and writes, compute "
    "roof at 100 %",
}


@dataclass(frozen=True)
class RooflineCard:
    """The three numbers of a device the roofline needs."""

    name: str
    peak_flops_per_s: float
    bandwidth_bytes_per_s: float
    op_overhead_s: float

    def __post_init__(self) -> None:
        if not (self.peak_flops_per_s > 0 and self.bandwidth_bytes_per_s > 0):
            raise ValueError(f"card {self.name!r}: peak and bandwidth must be > 0")
        if not self.op_overhead_s >= 0:
            raise ValueError(f"card {self.name!r}: op_overhead_s must be >= 0")

    @property
    def ridge_flops_per_byte(self) -> float:
        """Arithmetic intensity above which a stage is compute bound."""
        return self.peak_flops_per_s / self.bandwidth_bytes_per_s


def card_for(name: str, dtype: str = "fp32", path: str | None = None) -> RooflineCard:
    """A :class:`RooflineCard` from ``compute/data/hardware.yaml``: the card's FP32 vector
    peak (``peak_flops_fp32``) for ``fp32``, its 16-bit tensor rate (``peak_flops_bf16``)
    for ``fp16``/``bf16``; its ``op_overhead_s``."""
    card = hardware_card(name, path)
    if dtype == "fp32":
        peak = card.peak_flops_fp32
        if peak is None:
            raise ScenarioError(f"hardware card {name!r} has no peak_flops_fp32", path=path)
    elif dtype in ("fp16", "bf16"):
        peak = card.peak_flops
    else:
        raise ScenarioError(f"dtype {dtype!r} must be fp32, fp16 or bf16", path=path)
    if card.op_overhead_s is None:
        raise ScenarioError(f"hardware card {name!r} has no op_overhead_s", path=path)
    return RooflineCard(name, peak, card.memory_bandwidth_bytes_per_s, card.op_overhead_s)


@dataclass(frozen=True)
class Efficiency:
    """Fractions of the compute and memory roofs a stage attains."""

    compute: float
    memory: float

    def __post_init__(self) -> None:
        if not (self.compute > 0 and self.memory > 0):
            raise ValueError(f"efficiencies {self} must be > 0")


def ideal_time_s(count: StageCount, card: RooflineCard) -> float:
    """``max(F / P, B / W)``: the stage at the roof."""
    return max(count.flops / card.peak_flops_per_s, count.bytes_moved / card.bandwidth_bytes_per_s)


def bound(count: StageCount, card: RooflineCard) -> str:
    """``compute`` or ``memory``: which roof limits the stage on ``card``."""
    compute = count.flops / card.peak_flops_per_s
    return "compute" if compute >= count.bytes_moved / card.bandwidth_bytes_per_s else "memory"


def roofline_time_s(count: StageCount, card: RooflineCard, efficiency: Efficiency) -> float:
    """``max(F / (P e_c), B / (W e_m)) + n o``."""
    return (
        max(
            count.flops / (card.peak_flops_per_s * efficiency.compute),
            count.bytes_moved / (card.bandwidth_bytes_per_s * efficiency.memory),
        )
        + count.operators * card.op_overhead_s
    )


def calibrate(
    counts: Mapping[str, StageCount], measured_s: Mapping[str, float], card: RooflineCard
) -> dict[str, Efficiency]:
    """Per stage, the fraction of the roof attained on the measured device:
    ``a = max(F / P, B / W) / (t_measured - n o)``, used as both efficiencies. Where the
    overhead alone explains the time (``t <= n o``) the stage is taken as overhead bound
    and ``a = 1`` (its roof time is then at most what the overhead left)."""
    out = {}
    for stage, count in counts.items():
        if stage not in measured_s:
            raise KeyError(f"no measured time for stage {stage!r}")
        busy_s = measured_s[stage] - count.operators * card.op_overhead_s
        ideal = ideal_time_s(count, card)
        attained = 1.0 if busy_s <= 0 or ideal <= 0 else min(ideal / busy_s, 1.0)
        out[stage] = Efficiency(attained, attained)
    return out


def kernel_class(count: StageCount) -> str:
    """``network`` for a stage counted by the torch FLOP counter or from an ONNX graph,
    ``array`` for a stage with a stated (NumPy) count."""
    return NETWORK_KERNELS if is_network_count(count.method) else ARRAY_KERNELS


def calibrate_by_kernel_class(
    counts: Mapping[str, StageCount], measured_s: Mapping[str, float], card: RooflineCard
) -> dict[str, Efficiency]:
    """Per stage, the efficiency of the roof its kernel class is bound by (module doc):
    ``e = roof time / (t_measured - n o)`` on that roof, 1 on the other. Where the overhead
    alone explains the time (``t <= n o``) or the roof time is 0, ``e = 1``."""
    out = {}
    for stage, count in counts.items():
        if stage not in measured_s:
            raise KeyError(f"no measured time for stage {stage!r}")
        busy_s = measured_s[stage] - count.operators * card.op_overhead_s
        compute_bound = KERNEL_CLASS_ROOF[kernel_class(count)] == "compute"
        roof_s = (
            count.flops / card.peak_flops_per_s
            if compute_bound
            else count.bytes_moved / card.bandwidth_bytes_per_s
        )
        attained = 1.0 if busy_s <= 0 or roof_s <= 0 else min(roof_s / busy_s, 1.0)
        out[stage] = Efficiency(attained, 1.0) if compute_bound else Efficiency(1.0, attained)
    return out


def bound_with(count: StageCount, card: RooflineCard, efficiency: Efficiency) -> str:
    """``compute`` or ``memory``: which term of :func:`roofline_time_s` is the larger."""
    compute = count.flops / (card.peak_flops_per_s * efficiency.compute)
    memory = count.bytes_moved / (card.bandwidth_bytes_per_s * efficiency.memory)
    return "compute" if compute >= memory else "memory"


def project(
    counts: Mapping[str, StageCount],
    efficiencies: Mapping[str, Efficiency],
    target: RooflineCard,
) -> dict[str, float]:
    """Stage times on ``target`` with the calibrated efficiencies."""
    return {
        stage: roofline_time_s(count, target, efficiencies[stage])
        for stage, count in counts.items()
    }


def measure_copy_bandwidth_bytes_per_s(size_bytes: int = 256 << 20, repeats: int = 7) -> float:
    """A STREAM-like copy with NumPy: ``2 x size / best time`` (each element read once and
    written once; the array is far larger than the caches of a small host)."""
    source = np.ones(size_bytes // 8)
    target = np.empty_like(source)
    np.copyto(target, source)  # fault the pages in first
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        np.copyto(target, source)
        best = min(best, time.perf_counter() - start)
    return 2 * source.nbytes / best


def measure_op_overhead_s(repeats: int = 2000) -> float:
    """Per-operator dispatch overhead of eager torch on this host: the median time of a
    one-element ``torch.add`` (its arithmetic is negligible)."""
    import torch

    a = torch.ones(1)
    b = torch.ones(1)
    for _ in range(100):
        torch.add(a, b)
    times = np.empty(repeats)
    for i in range(repeats):
        start = time.perf_counter()
        torch.add(a, b)
        times[i] = time.perf_counter() - start
    return float(np.median(times))


def measure_matmul_flops_per_s(size: int = 2048, repeats: int = 7) -> float:
    """The FP32 rate of one ``size x size`` torch matrix product on this host with torch's
    current threads: ``2 size^3 / best time``. A compute-bound kernel's achieved rate, a
    lower bound on the peak (used as the peak where no card describes the host)."""
    import torch

    a = torch.randn(size, size)
    b = torch.randn(size, size)
    for _ in range(2):
        torch.matmul(a, b)
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        torch.matmul(a, b)
        best = min(best, time.perf_counter() - start)
    return 2.0 * size**3 / best
