"""Projecting a measured perception profile onto another card (``gocfdr profile --from``).

Projecting (:func:`project_profile`): each stage's mean counted work and mean measured time
calibrate its efficiency on the measured device; every frame's counted work is then
projected onto the target card (:func:`.roofline.project`), and those per-frame times are
the projected profile's empirical stage samples. Two efficiency models (``efficiency``):

- ``kernel-class`` (default, :func:`.roofline.calibrate_by_kernel_class`): a torch stage
  (convolutions, matrix products) gets a compute efficiency from its own time and FLOPs,
  a NumPy stage a memory efficiency from its own time and the bytes it reads and writes;
  nothing is borrowed between stages;
- ``roof-fraction`` (:func:`.roofline.calibrate`): both efficiencies are the stage's
  attained fraction of ``max(F / P, B / W)``; the NumPy stages take the torch stages' median
  fraction (``stated_efficiency="torch"``) or their own (``"own"``).

The assumption that the efficiency carries over is written into ``projection.json`` and
the profile's header.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from gocfdr_des.perception import profile_files as pf
from gocfdr_des.perception.flops import StageCount, is_network_count
from gocfdr_des.perception.roofline import (
    KERNEL_CLASS_NOTES,
    KERNEL_CLASS_ROOF,
    Efficiency,
    RooflineCard,
    bound,
    bound_with,
    calibrate,
    calibrate_by_kernel_class,
    card_for,
    kernel_class,
    project,
)

KERNEL_CLASS = "kernel-class"
ROOF_FRACTION = "roof-fraction"
EFFICIENCY_MODELS = (KERNEL_CLASS, ROOF_FRACTION)

ASSUMPTIONS = {
    KERNEL_CLASS: (
        "Each stage's kind of kernel fixes the roof its measured time calibrates: a torch "
        "stage (convolutions, matrix products) is compute bound, e_compute = (FLOPs / peak) "
        "/ (measured time - operators x overhead); a NumPy stage is memory bound, e_memory "
        "= (bytes read and written / bandwidth) / (measured time - operators x overhead); "
        "the other roof is taken at 100 %. Each stage keeps its own efficiency on the "
        "target (none is borrowed from another stage), so a torch stage scales with the "
        "peak ratio and a NumPy stage with the bandwidth ratio, and pays the target card's "
        "per-operator overhead for every operator it dispatched on the measured device. A "
        "first-order estimate, not a measurement."
    ),
    ROOF_FRACTION: (
        "Each stage attains the same fraction of the roofline (max(FLOPs / peak, bytes / "
        "bandwidth)) on the target as it did on the measured device, with e_compute = "
        "e_memory = that fraction, and pays the target card's per-operator overhead for "
        "every operator it dispatched on the measured device. The NumPy stages (stated "
        "operation counts) take the median fraction of the torch stages unless projected "
        "with their own (--stated-efficiency own). A first-order estimate, not a measurement."
    ),
}


def card_json(card: RooflineCard) -> dict[str, Any]:
    return {
        "name": card.name,
        "peak_flops_per_s": card.peak_flops_per_s,
        "bandwidth_bytes_per_s": card.bandwidth_bytes_per_s,
        "op_overhead_s": card.op_overhead_s,
    }


def _counts_from(doc: Mapping[str, Any]) -> tuple[dict[str, StageCount], list[dict]]:
    stages = {
        stage: StageCount(
            stage,
            e["flops"],
            e["bytes_read"],
            e["bytes_written"],
            int(e["operators"]),
            e["method"],
        )
        for stage, e in doc["stages"].items()
    }
    frames = len(next(iter(doc["per_frame"].values())))
    per_frame = [
        {
            stage: StageCount(
                stage,
                f["flops"],
                f["bytes_read"],
                f["bytes_written"],
                int(f["operators"]),
                stages[stage].method,
            )
            for stage, rows in doc["per_frame"].items()
            for f in [rows[i]]
        }
        for i in range(frames)
    ]
    return stages, per_frame


def calibrated(efficiency: Efficiency, cls: str) -> float:
    """The efficiency of the roof a kernel class is calibrated on."""
    return efficiency.compute if KERNEL_CLASS_ROOF[cls] == "compute" else efficiency.memory


def stage_efficiencies(
    means: Mapping[str, StageCount],
    measured_s: Mapping[str, float],
    here: RooflineCard,
    efficiency: str = KERNEL_CLASS,
    stated_efficiency: str = "torch",
) -> tuple[dict[str, Efficiency], dict[str, str]]:
    """Per stage its efficiencies on the measured device and where they come from, under
    the model ``efficiency`` (module doc)."""
    if efficiency == KERNEL_CLASS:
        eff = calibrate_by_kernel_class(means, measured_s, here)
        return eff, {s: KERNEL_CLASS_NOTES[kernel_class(c)] for s, c in means.items()}
    if efficiency != ROOF_FRACTION:
        raise ValueError(f"efficiency {efficiency!r} must be one of {EFFICIENCY_MODELS}")
    if stated_efficiency not in ("torch", "own"):
        raise ValueError(f"stated_efficiency {stated_efficiency!r} must be 'torch' or 'own'")
    eff = calibrate(means, measured_s, here)
    origin = {s: "own" for s in means}
    torch_stages = [s for s, c in means.items() if is_network_count(c.method)]
    if stated_efficiency == "torch" and torch_stages:
        median = float(np.median([eff[s].compute for s in torch_stages]))
        for stage, count in means.items():
            if not is_network_count(count.method):
                eff[stage] = Efficiency(median, median)
                origin[stage] = "median of the torch stages"
    return eff, origin


def _stage_entries(
    means: Mapping[str, StageCount],
    measured_s: Mapping[str, float],
    efficiencies: Mapping[str, Efficiency],
    origin: Mapping[str, str],
    samples: Mapping[str, list[float]],
    target: RooflineCard,
    efficiency: str,
) -> dict[str, dict[str, Any]]:
    """The ``stages`` block of ``projection.json``."""
    mean_projected = project(means, efficiencies, target)
    out = {}
    for s, count in means.items():
        e = efficiencies[s]
        entry: dict[str, Any] = {"attained_fraction_of_roof": e.compute}
        if efficiency == KERNEL_CLASS:
            cls = kernel_class(count)
            entry = {
                "kernel_class": cls,
                "calibrated_roof": KERNEL_CLASS_ROOF[cls],
                "attained_fraction_of_roof": calibrated(e, cls),
                "efficiency_compute": e.compute,
                "efficiency_memory": e.memory,
            }
        entry |= {
            "efficiency_from": origin[s],
            "measured_mean_s": measured_s[s],
            "projected_mean_work_s": mean_projected[s],
            "projected_frames_mean_s": float(np.mean(samples[s])),
            "bound_on_target": bound_with(count, target, e)
            if efficiency == KERNEL_CLASS
            else bound(count, target),
        }
        out[s] = entry
    return out


def project_profile(
    source: Path,
    target_card: str,
    out: Path,
    *,
    name: str,
    description: str,
    dtype: str = "fp32",
    servers: int = 1,
    efficiency: str = KERNEL_CLASS,
    stated_efficiency: str = "torch",
    validation: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Project the measured profile in ``source`` onto ``target_card`` (module doc) and
    write a profile folder in ``out``; returns the ``projection.json`` document.

    ``validation``: the validated error the projection carries as its uncertainty
    (:func:`.projection_validation.validated_error`), written beside the stages.

    ``efficiency``: ``kernel-class`` (default) or ``roof-fraction`` (module doc).
    ``stated_efficiency`` (``roof-fraction`` only): what the NumPy stages attain on the
    target, ``torch`` the median attained fraction of the torch stages, ``own`` their own."""
    doc = pf.read_json(source / pf.FLOPS_JSON)
    means, per_frame = _counts_from(doc)
    here = RooflineCard(**doc["card"])
    measured = {s: e["measured_mean_s"] for s, e in doc["stages"].items()}
    efficiencies, origin = stage_efficiencies(means, measured, here, efficiency, stated_efficiency)
    target = card_for(target_card, dtype)
    samples: dict[str, list[float]] = {s: [] for s in means}
    for frame in per_frame:
        for stage, seconds in project(frame, efficiencies, target).items():
            samples[stage].append(seconds)
    assumption = ASSUMPTIONS[efficiency]
    projection = {
        "version": pf.FORMAT_VERSION,
        "source": _relative(source, out),
        "measured_on": doc["card"],
        "target": {**card_json(target), "dtype": dtype},
        "efficiency": efficiency,
        "assumption": assumption,
        **({"stated_efficiency": stated_efficiency} if efficiency == ROOF_FRACTION else {}),
        "stages": _stage_entries(
            means, measured, efficiencies, origin, samples, target, efficiency
        ),
        **({"validated_error": dict(validation)} if validation else {}),
    }
    flags = f"--efficiency {efficiency}" + (
        f" --stated-efficiency {stated_efficiency}" if efficiency == ROOF_FRACTION else ""
    )
    _write_projected_folder(
        source, out, doc, samples, projection,
        name=name, description=description, servers=servers,
        command=f"--card {target_card} --dtype {dtype} {flags}",
    )  # fmt: skip
    return projection


def _write_projected_folder(
    source: Path,
    out: Path,
    doc: Mapping[str, Any],
    samples: Mapping[str, list[float]],
    projection: Mapping[str, Any],
    *,
    name: str,
    description: str,
    servers: int,
    command: str,
) -> None:
    """``profile.yaml`` (the projected samples, with the projection's provenance), the
    measured folder's count / payload / accuracy files, ``projection.json``."""
    out.mkdir(parents=True, exist_ok=True)
    target = projection["target"]
    comment = (
        f"Projected with gocfdr profile --from {_relative(source, out)} {command}:\n"
        "a roofline projection of the counted FLOPs / bytes of "
        f"{doc['frames']} frames at {doc['resolution'][0]}x{doc['resolution'][1]} measured on "
        f"{doc['card']['name']} ({doc['device']}), not a measurement.\n"
        f"{projection['assumption']}"
    )
    error = projection.get("validated_error")
    if error:
        low, high = error["ratio_range"]
        comment += (
            f"\nValidated error (network stages, projected / published YOLO11n-seg times): "
            f"ratios {low:g} to {high:g}, a factor of {error['factor']:g} either way."
        )
    pf.write_profile_yaml(
        out,
        name=name,
        description=description,
        source=f"roofline projection onto {target['name']} ({target['dtype']}) of "
        f"{_relative(source, out)}",
        samples_s=samples,
        servers=servers,
        comment=comment,
    )
    for file in (pf.FLOPS_JSON, pf.REPRESENTATIONS_JSON, pf.ACCURACY_JSON):
        if (source / file).is_file():
            shutil.copyfile(source / file, out / file)
    pf.write_json(out / pf.PROJECTION_JSON, projection)


#: the shipped projected profiles of scenarios/profiles/: folder -> (target card, servers,
#: profile name), each projected from scenarios/profiles/cpu_measured (make profiles)
SHIPPED_PROJECTIONS: dict[str, tuple[str, int, str]] = {
    "rtx2060_projected": ("rtx-2060", 1, "rtx2060-projected"),
    "a100x4_projected": ("a100-40gb-sxm", 4, "a100x4-projected"),
    "jetson_orin_projected": ("jetson-agx-orin-64gb", 1, "jetson-orin-projected"),
}


def reproject_shipped(
    profiles: Path,
    out: Path,
    efficiency: str = KERNEL_CLASS,
    calibration: Path | None = None,
) -> dict[str, dict[str, Any]]:
    """Project ``profiles/cpu_measured`` onto every card of :data:`SHIPPED_PROJECTIONS`
    into ``out/<folder>`` (``out = profiles`` rewrites the shipped ones, as ``make
    projected-profiles`` does), each with the validated error of ``calibration`` when
    given; returns each folder's ``projection.json`` document."""
    from gocfdr_des.perception.projection_validation import validated_error

    validation = validated_error(calibration) if calibration is not None else None
    docs = {}
    for folder, (card, servers, name) in SHIPPED_PROJECTIONS.items():
        docs[folder] = project_profile(
            profiles / "cpu_measured",
            card,
            out / folder,
            name=name,
            description=f"{card} (fp32), projected by roofline from the measured cpu_measured",
            servers=servers,
            efficiency=efficiency,
            validation=validation,
        )
    return docs


def _relative(path: Path, start: Path) -> str:
    try:
        return os.path.relpath(path.resolve(), start.resolve())
    except ValueError:
        return str(path.resolve())
