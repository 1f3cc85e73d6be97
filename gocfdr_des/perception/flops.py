"""Counted work of a perception stage: floating-point operations and bytes moved.

Torch stages are counted by running them once under
:class:`torch.utils.flop_counter.FlopCounterMode` (a matrix product of ``m x k`` by
``k x n`` is ``2 m n k`` FLOPs, a convolution ``2 x output elements x C_in / groups x
kernel area``; elementwise operations are not counted, so the figure is the
multiply-accumulate work that dominates a network) and, in the same pass, under a dispatch
mode that adds up the bytes of every tensor each operator reads and writes and counts the
operators (view operators move no data and are skipped). That is the traffic of an
unfused eager execution, every operator reading its inputs from memory and writing its
outputs back: an upper bound on DRAM traffic where caches or fused kernels keep
intermediates on chip.

NumPy stages (back-projection, edge-point selection, contour fitting) state their operation
count in closed form from their input sizes and their bytes from the array sizes they read
and write (:func:`stated_count`); the formula is carried in ``method``.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class StageCount:
    """Work of one stage on one frame."""

    stage: str
    flops: float
    bytes_read: float
    bytes_written: float
    operators: int  # dispatched operators (kernels on an accelerator); 0 for a stated count
    method: str  # "torch.utils.flop_counter" or the stated closed form

    @property
    def bytes_moved(self) -> float:
        return self.bytes_read + self.bytes_written

    @property
    def arithmetic_intensity(self) -> float:
        """FLOPs per byte moved (0 when nothing moves)."""
        return self.flops / self.bytes_moved if self.bytes_moved else 0.0

    def to_json(self) -> dict[str, Any]:
        return {
            **asdict(self),
            "bytes_moved": self.bytes_moved,
            "arithmetic_intensity": self.arithmetic_intensity,
        }

    def __add__(self, other: StageCount) -> StageCount:
        method = self.method if self.method == other.method else f"{self.method} + {other.method}"
        return StageCount(
            self.stage,
            self.flops + other.flops,
            self.bytes_read + other.bytes_read,
            self.bytes_written + other.bytes_written,
            self.operators + other.operators,
            method,
        )


TORCH_METHOD = "torch.utils.flop_counter"
GRAPH_METHOD = "onnx graph (onnx-tool MACs x 2; node input + output bytes)"
"""The count of an ONNX network's graph (:mod:`.onnx_segmenter`)."""


def is_network_count(method: str) -> bool:
    """Whether a count of this ``method`` is a network's (torch's counter or an ONNX graph,
    possibly with the torch pre/post-processing around it), not a stated NumPy count."""
    return method == TORCH_METHOD or method.startswith(GRAPH_METHOD)


def _tensor_bytes(values: Iterable[Any]) -> float:
    import torch

    total = 0.0
    for value in values:
        if isinstance(value, torch.Tensor):
            total += value.numel() * value.element_size()
        elif isinstance(value, list | tuple):
            total += _tensor_bytes(value)
    return total


@contextlib.contextmanager
def _without_triton() -> Iterator[None]:
    """Hide ``triton`` from imports for the duration (unless it is already imported).

    The flop counter tries ``import triton`` (to count Triton kernels, which CPU torch never
    runs), and running modules under the dispatch modes imports ``torch._dynamo``, which
    probes for triton too. Triton's bundled LLVM crashes the process (SIGSEGV on import)
    once Mesa's llvmpipe is loaded, which MuJoCo's EGL renderer on a CPU does: a profile
    that renders its frames in-process, or a test session that rendered before, would die
    here. With ``sys.modules["triton"] = None`` those imports see no triton; the mark is
    removed afterwards, so later imports of triton elsewhere are unaffected (modules first
    imported inside, such as ``torch._dynamo``, keep having seen no triton)."""
    hide = "triton" not in sys.modules
    if hide:
        sys.modules["triton"] = None  # type: ignore[assignment]  # import triton -> ImportError
    try:
        yield
    finally:
        if hide and sys.modules.get("triton", 0) is None:
            del sys.modules["triton"]


def count_torch(stage: str, run: Callable[[], Any]) -> tuple[StageCount, Any]:
    """Run ``run()`` once under the FLOP counter and the byte-counting dispatch mode;
    returns the count and ``run``'s result."""
    with _without_triton():
        return _count_torch(stage, run)


def _count_torch(stage: str, run: Callable[[], Any]) -> tuple[StageCount, Any]:
    from torch.utils._python_dispatch import TorchDispatchMode
    from torch.utils.flop_counter import FlopCounterMode

    class _Bytes(TorchDispatchMode):
        def __init__(self) -> None:
            super().__init__()
            self.read = 0.0
            self.written = 0.0
            self.operators = 0

        def __torch_dispatch__(self, func, types, args=(), kwargs=None):
            out = func(*args, **(kwargs or {}))
            if not getattr(func, "is_view", False):
                self.operators += 1
                self.read += _tensor_bytes(args) + _tensor_bytes((kwargs or {}).values())
                self.written += _tensor_bytes(out if isinstance(out, list | tuple) else (out,))
            return out

    counter = FlopCounterMode(display=False)
    moved = _Bytes()
    with counter, moved:
        result = run()
    count = StageCount(
        stage,
        float(counter.get_total_flops()),
        moved.read,
        moved.written,
        moved.operators,
        TORCH_METHOD,
    )
    return count, result


def stated_count(
    stage: str,
    flops: float,
    reads: Iterable[np.ndarray],
    writes: Iterable[np.ndarray],
    method: str,
    operators: int = 0,
) -> StageCount:
    """A NumPy stage: ``flops`` from the stated closed form ``method``, bytes from the
    arrays it reads and writes; ``operators``: the kernels it would launch on an
    accelerator (0: not stated)."""
    return StageCount(
        stage,
        float(flops),
        float(sum(np.asarray(a).nbytes for a in reads)),
        float(sum(np.asarray(a).nbytes for a in writes)),
        operators,
        method,
    )


def linear_flops(batch: int, in_features: int, out_features: int) -> int:
    """Closed form of a dense layer's matrix product: ``2 x batch x in x out``."""
    return 2 * batch * in_features * out_features


def conv2d_flops(
    batch: int, in_channels: int, out_channels: int, kernel: tuple[int, int],
    out_hw: tuple[int, int], groups: int = 1,
) -> int:  # fmt: skip
    """Closed form of a 2-D convolution: ``2 x N x C_out x H_out x W_out x C_in / groups x
    k_h x k_w``."""
    return (
        2 * batch * out_channels * out_hw[0] * out_hw[1]
        * (in_channels // groups) * kernel[0] * kernel[1]
    )  # fmt: skip


def mean_counts(counts: Iterable[StageCount]) -> dict[str, StageCount]:
    """Per stage, the mean over frames of each figure (operators rounded)."""
    by_stage: dict[str, list[StageCount]] = {}
    for count in counts:
        by_stage.setdefault(count.stage, []).append(count)
    out = {}
    for stage, items in by_stage.items():
        n = len(items)
        out[stage] = StageCount(
            stage,
            sum(c.flops for c in items) / n,
            sum(c.bytes_read for c in items) / n,
            sum(c.bytes_written for c in items) / n,
            round(sum(c.operators for c in items) / n),
            items[0].method,
        )
    return out


def counts_json(counts: Mapping[str, StageCount]) -> dict[str, dict[str, Any]]:
    return {stage: count.to_json() for stage, count in counts.items()}
