"""The perception roofline against published timings of YOLO11n-seg, the paper's
segmentation network: ``gocfdr profile --calibrate`` measures, ``gocfdr profile
--validate`` tabulates (``reports/perception/projection_validation.md``).

Inputs, each in a file, none typed into this module:

- **published** (``perception/data/published_timings.yaml``): per (device, runtime) pair
  the published time, its source and URL, the date it was looked up, and what the source
  leaves open (precision, image size, threads);
- **the calibration** (``reports/perception/conv_calibration.json``, written by
  :func:`write_calibration`): :class:`~.yolo_cost.Yolo11SegCost`, a network of YOLO11n-seg's
  layer recipe and cost, counted with :func:`.flops.count_torch` at each published input
  size, and timed on this host with 1 and 2 torch threads (best of ``repeats`` after a
  warm-up; the host is shared, the best run is the least disturbed), with the card of this
  host (its ``cpu_id`` matches ``/proc/cpuinfo``) and the per-operator overhead measured now;
- **the cards** (``compute/data/hardware.yaml``) of the targets.

The projection is the perception roofline's ``kernel-class`` model (:mod:`.roofline`) for a
network stage: ``e_c = (F / P_host) / (t_host - n o_host)`` with ``P_host`` the host card's
peak x threads / cores, then on the target ``t = max(F / (P e_c), B / W) + n o``, where
``P`` is the target's FP32 vector peak or, for FP16, its tensor rate, and ``B`` the bytes
of the eager count scaled to the target's bytes per value (FP16: half the FP32 bytes).
Nothing is fitted to the published times; the ratio projected / published is reported,
whatever it is.
"""

from __future__ import annotations

import datetime as dt
import os
import platform
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from gocfdr_des.compute.cards import DTYPE_BYTES, host_cpu_id
from gocfdr_des.errors import ScenarioError
from gocfdr_des.perception import profile_files as pf
from gocfdr_des.perception.flops import TORCH_METHOD, StageCount
from gocfdr_des.perception.roofline import (
    Efficiency,
    RooflineCard,
    bound_with,
    card_for,
    roofline_time_s,
)
from gocfdr_des.reporting.tables import markdown_table

#: the marker of a pymdownx.snippets section (docs/perception.md includes the section)
SNIPPET = "--8<-- "
CALIBRATION_THREADS = (1, 2)
CALIBRATION_INPUT_HW = (640, 640)
FORMAT_VERSION = 1


@dataclass(frozen=True)
class PublishedTiming:
    """One published (device, runtime) time of YOLO11n-seg (``published_timings.yaml``)."""

    key: str
    label: str
    card: str
    dtype: str
    input_hw: tuple[int, int]
    published_ms: float
    spread_ms: float | None
    runtime: str
    source: str
    url: str
    looked_up: str
    assumptions: str
    strength: str


def published_document(path: Path | None = None) -> dict[str, Any]:
    """The published timings file (package data unless ``path`` is given)."""
    if path is not None:
        return yaml.safe_load(path.read_text(encoding="utf-8"))
    text = resources.files("gocfdr_des.perception").joinpath("data", "published_timings.yaml")
    return yaml.safe_load(text.read_text(encoding="utf-8"))


def published_timings(doc: Mapping[str, Any] | None = None) -> list[PublishedTiming]:
    """The ``timings`` of the published file, in its order."""
    doc = published_document() if doc is None else doc
    return [
        PublishedTiming(
            key=str(t["key"]),
            label=str(t["label"]),
            card=str(t["card"]),
            dtype=str(t["dtype"]),
            input_hw=(int(t["input_hw"][0]), int(t["input_hw"][1])),
            published_ms=float(t["published_ms"]),
            spread_ms=None if t.get("spread_ms") is None else float(t["spread_ms"]),
            runtime=str(t["runtime"]),
            source=" ".join(str(t["source"]).split()),
            url=str(t["url"]),
            looked_up=str(t["looked_up"]),
            assumptions=" ".join(str(t["assumptions"]).split()),
            strength=str(t["strength"]),
        )
        for t in doc["timings"]
    ]


# -- calibration: measured on this host (torch) -------------------------------------------


def _hw_key(hw: Sequence[int]) -> str:
    return f"{hw[0]}x{hw[1]}"


def _count_network(net: Any, hw: tuple[int, int]) -> dict[str, float]:
    """FLOPs, bytes and operators of one batch-1 forward pass at ``hw`` (height, width)."""
    import torch

    from gocfdr_des.perception.flops import count_torch

    x = torch.zeros(1, 3, *hw)
    with torch.inference_mode():
        count, _ = count_torch("segmentation", lambda: net(x))
    return {
        "flops": count.flops,
        "bytes_read": count.bytes_read,
        "bytes_written": count.bytes_written,
        "operators": count.operators,
    }


def _time_network_s(net: Any, threads: int, warmup: int, repeats: int) -> list[float]:
    """Wall-clock times of ``repeats`` forward passes at the calibration input size with
    ``threads`` torch threads (after ``warmup`` untimed ones)."""
    import torch

    torch.set_num_threads(threads)
    x = torch.zeros(1, 3, *CALIBRATION_INPUT_HW)
    times = []
    with torch.inference_mode():
        for _ in range(warmup):
            net(x)
        for _ in range(repeats):
            start = time.perf_counter()
            net(x)
            times.append(time.perf_counter() - start)
    return times


def calibrate_conv_network(
    input_sizes: Sequence[tuple[int, int]] = (), warmup: int = 2, repeats: int = 7
) -> dict[str, Any]:
    """Count the YOLO11n-seg-cost network at every published input size (and
    ``input_sizes``), time it here with each of :data:`CALIBRATION_THREADS`, and return the
    calibration document (module doc). Restores torch's thread count."""
    import torch

    from gocfdr_des.perception.profiler import HOST_MEASURED_CARD, default_cpu_card
    from gocfdr_des.perception.roofline import measure_op_overhead_s
    from gocfdr_des.perception.yolo_cost import Yolo11SegCost, parameter_count

    card = default_cpu_card()
    if card == HOST_MEASURED_CARD:
        raise RuntimeError("no card of compute/data/hardware.yaml describes this host's CPU")
    torch.manual_seed(0)
    net = Yolo11SegCost().eval()
    sizes = {CALIBRATION_INPUT_HW, *(t.input_hw for t in published_timings()), *input_sizes}
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    overhead_s = measure_op_overhead_s()
    timed = {str(n): _time_network_s(net, n, warmup, repeats) for n in CALIBRATION_THREADS}
    torch.set_num_threads(before)
    return {
        "version": FORMAT_VERSION,
        "network": "Yolo11SegCost (gocfdr_des/perception/yolo_cost.py)",
        "parameters": parameter_count(net),
        "counts": {_hw_key(hw): _count_network(net, hw) for hw in sorted(sizes)},
        "timed_input_hw": list(CALIBRATION_INPUT_HW),
        "times_s": timed,
        "statistic": f"best of {repeats} after {warmup} warm-up passes",
        "host": _host_document(card, overhead_s),
    }


def _host_document(card: str, overhead_s: float) -> dict[str, Any]:
    """Where and when the calibration ran: the card of this host, its CPU as
    ``/proc/cpuinfo`` names it, the overhead measured now, torch, the load."""
    import torch

    try:
        load = [round(v, 2) for v in os.getloadavg()]
    except OSError:
        load = []
    return {
        "card": card,
        "cpu_id": str(host_cpu_id()),
        "cores": os.cpu_count() or 1,
        "op_overhead_s": overhead_s,
        "measured_at": dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "load_average_after": load,
        "machine": platform.machine(),
        "torch": torch.__version__,
    }


def write_calibration(out: Path) -> dict[str, Any]:
    """:func:`calibrate_conv_network`, written to ``out`` (JSON)."""
    doc = calibrate_conv_network()
    out.parent.mkdir(parents=True, exist_ok=True)
    pf.write_json(out, doc)
    return doc


# -- projection and table: from the files, no torch ---------------------------------------


def network_count(calibration: Mapping[str, Any], hw: Sequence[int]) -> StageCount:
    """The counted work of the network at input ``hw`` (from the calibration)."""
    c = calibration["counts"][_hw_key(hw)]
    return StageCount(
        "segmentation",
        c["flops"],
        c["bytes_read"],
        c["bytes_written"],
        int(c["operators"]),
        TORCH_METHOD,
    )


def host_card(calibration: Mapping[str, Any], threads: int) -> RooflineCard:
    """The host's roofline card for ``threads`` torch threads: the card's FP32 peak x
    threads / cores, its bandwidth, the per-operator overhead measured with the calibration."""
    host = calibration["host"]
    base = card_for(host["card"], "fp32")
    peak = base.peak_flops_per_s * min(threads, host["cores"]) / host["cores"]
    return RooflineCard(base.name, peak, base.bandwidth_bytes_per_s, host["op_overhead_s"])


def compute_efficiency(calibration: Mapping[str, Any], threads: int) -> float:
    """``e_c = (F / P_host) / (t_best - n o_host)`` of the timed network (module doc)."""
    count = network_count(calibration, calibration["timed_input_hw"])
    card = host_card(calibration, threads)
    busy_s = min(calibration["times_s"][str(threads)]) - count.operators * card.op_overhead_s
    return min(count.flops / card.peak_flops_per_s / busy_s, 1.0)


def target_count(count: StageCount, dtype: str) -> StageCount:
    """``count`` with its bytes scaled from FP32 to ``dtype`` values."""
    scale = DTYPE_BYTES[dtype] / DTYPE_BYTES["fp32"]
    return StageCount(
        count.stage,
        count.flops,
        count.bytes_read * scale,
        count.bytes_written * scale,
        count.operators,
        count.method,
    )


def projected_s(
    calibration: Mapping[str, Any], timing: PublishedTiming, threads: int, dtype: str = ""
) -> tuple[float, str]:
    """The roofline time of the network on ``timing``'s card at its input size and
    precision (``dtype`` overrides it), calibrated with ``threads`` threads here, and the
    roof that bounds it there."""
    dtype = dtype or timing.dtype
    count = target_count(network_count(calibration, timing.input_hw), dtype)
    target = card_for(timing.card, dtype)
    efficiency = Efficiency(compute_efficiency(calibration, threads), 1.0)
    return roofline_time_s(count, target, efficiency), bound_with(count, target, efficiency)


@dataclass(frozen=True)
class ValidationRow:
    """One published pair and its projections."""

    timing: PublishedTiming
    projected_s: dict[int, float]  # by calibration threads
    bound: str
    alternative_s: float | None  # FP32 projection of an FP16 pair (1 thread)

    def ratio(self, threads: int) -> float:
        """Projected over published."""
        return self.projected_s[threads] * 1e3 / self.timing.published_ms


def validation_rows(
    calibration: Mapping[str, Any], timings: Sequence[PublishedTiming]
) -> list[ValidationRow]:
    """Every published pair projected with each calibration thread count."""
    rows = []
    for timing in timings:
        by_threads = {n: projected_s(calibration, timing, n)[0] for n in CALIBRATION_THREADS}
        _, roof = projected_s(calibration, timing, CALIBRATION_THREADS[0])
        alternative = (
            projected_s(calibration, timing, CALIBRATION_THREADS[0], "fp32")[0]
            if timing.dtype != "fp32"
            else None
        )
        rows.append(ValidationRow(timing, by_threads, roof, alternative))
    return rows


def _g(value: float, digits: int = 3) -> str:
    return f"{value:.{digits}g}"


def _results_table(rows: Sequence[ValidationRow]) -> str:
    """Projected against published, one line per pair."""
    header = [
        "Pair (device, runtime)",
        "Input",
        "Precision",
        "Projected (ms), e_c of 1 thread",
        "Projected (ms), e_c of 2 threads",
        "Published (ms)",
        "Ratio (1 thread)",
        "Ratio (2 threads)",
        "Bound on target",
        "Strength",
    ]
    body = []
    for r in rows:
        t = r.timing
        spread = "" if t.spread_ms is None else f" +- {t.spread_ms:g}"
        body.append(
            [
                f"{t.label} (`{t.card}`)",
                f"{t.input_hw[0]}x{t.input_hw[1]}",
                t.dtype,
                f"{r.projected_s[1] * 1e3:.3g}",
                f"{r.projected_s[2] * 1e3:.3g}",
                f"{t.published_ms:g}{spread}",
                f"{r.ratio(1):.2f}",
                f"{r.ratio(2):.2f}",
                r.bound,
                t.strength,
            ]
        )
    return markdown_table(header, body)


def _inputs_table(calibration: Mapping[str, Any], rows: Sequence[ValidationRow]) -> str:
    """The counted work at each input and each target's roofline numbers."""
    header = ["Pair", "GFLOP", "MB moved", "operators", "target peak (FLOP/s)",
              "target bandwidth (B/s)", "overhead per operator (us)"]  # fmt: skip
    body = []
    for r in rows:
        t = r.timing
        count = target_count(network_count(calibration, t.input_hw), t.dtype)
        card = card_for(t.card, t.dtype)
        body.append([
            t.key, _g(count.flops / 1e9, 4), _g(count.bytes_moved / 1e6, 4),
            str(count.operators), _g(card.peak_flops_per_s), _g(card.bandwidth_bytes_per_s),
            _g(card.op_overhead_s * 1e6),
        ])  # fmt: skip
    return markdown_table(header, body)


def _calibration_lines(calibration: Mapping[str, Any]) -> list[str]:
    """What was timed here, on which host, and the efficiencies it gives."""
    host = calibration["host"]
    count = network_count(calibration, calibration["timed_input_hw"])
    hw = calibration["timed_input_hw"]
    lines = [
        f"- Network: {calibration['network']}, {calibration['parameters']:,} parameters, "
        f"{count.flops / 1e9:.4g} GFLOP, {count.bytes_moved / 1e6:.4g} MB moved (eager, "
        f"FP32) and {count.operators} operators at {hw[0]}x{hw[1]} (counted by "
        "`perception/flops.py`).",
        f"- Host: `{host['card']}` (`compute/data/hardware.yaml`), CPU {host['cpu_id']}, "
        f"{host['cores']} cores, torch {host['torch']}, measured {host['measured_at']} "
        f"(load average after: {', '.join(str(v) for v in host['load_average_after'])}); "
        f"per-operator overhead {host['op_overhead_s'] * 1e6:.3g} us (one-element "
        "torch.add).",
    ]
    for n in CALIBRATION_THREADS:
        times = calibration["times_s"][str(n)]
        card = host_card(calibration, n)
        lines.append(
            f"- {n} thread(s): {calibration['statistic']} = {min(times) * 1e3:.1f} ms "
            f"(all runs {min(times) * 1e3:.0f}-{max(times) * 1e3:.0f} ms) against a peak of "
            f"{card.peak_flops_per_s / 1e9:.4g} GFLOP/s: e_c = "
            f"{compute_efficiency(calibration, n):.3f}."
        )
    return lines


def validation_markdown(
    calibration: Mapping[str, Any], published: Mapping[str, Any] | None = None
) -> str:
    """The validation report: results, inputs, calibration, sources and assumptions."""
    published = published_document() if published is None else published
    rows = validation_rows(calibration, published_timings(published))
    net = published["network"]
    parts = [
        "# The perception roofline against published YOLO11n-seg timings\n",
        f"<!-- {SNIPPET}[start:validation] -->",
        "Projected: the roofline of `perception/roofline.py` (kernel-class model, a network "
        "stage: compute efficiency calibrated on this host, memory roof at 100 %) for a "
        "network of YOLO11n-seg's recipe and cost. Published: the times of the sources "
        "below. Ratio = projected / published; nothing is fitted to the published "
        "times. Generated by `gocfdr profile --validate` (`perception/projection_validation.py`) "
        "from `perception/data/published_timings.yaml`, the calibration JSON and "
        "`compute/data/hardware.yaml`.\n",
        _results_table(rows) + "\n",
        "### Counted work and target cards\n",
        _inputs_table(calibration, rows) + "\n",
        "### Calibration on this host\n",
        "\n".join(_calibration_lines(calibration)) + "\n",
        "### Published sources (typed from the sources named)\n",
        f"- Network ({net['name']}): published {float(net['published_parameters']) / 1e6:g} M "
        f"parameters, {net['published_gflops_at_640']:g} GFLOPs at 640 (an earlier version "
        f"of the table: {net['published_gflops_at_640_other']:g}); "
        f"{' '.join(str(net['source']).split())} URL: {net['url']}, looked up "
        f"{net['looked_up']}.",
        *(_source_line(r) for r in rows),
        "",
        "### Assumptions\n",
        "- The compute efficiency a conv network attains here, per core, is the one it "
        "attains on the target's roof (FP32 vector peak, or FP16 tensor rate): a CPU's "
        "oneDNN convolutions standing in for cuDNN / TensorRT kernels.",
        "- The bytes are those of an unfused eager execution (every operator reads its "
        "inputs from memory and writes its outputs back), scaled to the target's bytes per "
        "value; the operators are the eager ones, each paying the card's per-operator "
        "overhead. A TensorRT engine fuses operators, so both are upper bounds there.",
        "- Box decoding, NMS and mask assembly (post-processing) and image pre-processing "
        "are not counted.",
        "- No Jetson row: no published YOLO11n(-seg) time on a Jetson Orin is in this "
        "repository or was given with the figures above.",
        f"<!-- {SNIPPET}[end:validation] -->",
    ]
    return "\n".join(parts) + "\n"


def _source_line(row: ValidationRow) -> str:
    t = row.timing
    alt = (
        f" If FP32 instead: projected {row.alternative_s * 1e3:.3g} ms "
        f"(ratio {row.alternative_s * 1e3 / t.published_ms:.2f})."
        if row.alternative_s is not None
        else ""
    )
    return (
        f"- `{t.key}` (published, {t.runtime}): {t.source} URL: {t.url}, looked up "
        f"{t.looked_up}. Assumptions: {t.assumptions}{alt}"
    )


def validated_error(calibration_path: Path) -> dict[str, Any]:
    """What a projected profile carries as its uncertainty: the network roofline's
    projected-over-published ratio of every published pair (calibration of one thread, as
    :func:`validation_markdown`'s first ratio column), their range and the factor it
    spans either way. Only the network stages are validated so; the NumPy stages are not."""
    calibration = pf.read_json(calibration_path)
    rows = validation_rows(calibration, published_timings())
    threads = CALIBRATION_THREADS[0]
    ratios = {row.timing.key: round(row.ratio(threads), 4) for row in rows}
    low, high = min(ratios.values()), max(ratios.values())
    return {
        "calibration": calibration_path.name,
        "ratio_projected_over_published": ratios,
        "ratio_range": [low, high],
        "factor": round(max(high, 1 / low), 2),
        "applies_to": "the network stages (segmentation, sg_extraction): the roofline of "
        "the YOLO11n-seg-cost network against published YOLO11n-seg times "
        "(reports/perception/projection_validation.md); the NumPy stages are not validated",
    }


def write_validation_table(out: Path, calibration_path: Path) -> str:
    """:func:`validation_markdown` of the calibration file, written to ``out``; a file that
    is not a calibration document is a :class:`ScenarioError` naming it."""
    calibration = pf.read_json(calibration_path)
    rule = "not a calibration file of `gocfdr profile --calibrate`"
    try:
        text = validation_markdown(calibration)
    except ScenarioError:
        raise
    except (KeyError, IndexError, TypeError, ValueError) as exc:  # a document of another shape
        what = f"no {exc.args[0]!r} entry" if isinstance(exc, KeyError) else type(exc).__name__
        raise ScenarioError(f"{rule} ({what})", source=str(calibration_path)) from None
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding="utf-8")
    return text
