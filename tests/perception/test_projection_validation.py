"""The validation of the perception roofline against published YOLO11n-seg timings: the
committed table is exactly what its inputs give, each projected time is the closed form of
the roofline, the published numbers come from the published file only, and the network
of YOLO11n-seg's recipe has its published cost."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from gocfdr_des.perception import profile_files as pf
from gocfdr_des.perception import projection_validation as pv
from gocfdr_des.perception.roofline import card_for

from helpers import REPO

CALIBRATION = REPO / "reports" / "perception" / "conv_calibration.json"
TABLE = REPO / "reports" / "perception" / "projection_validation.md"


def _calibration() -> dict:
    return pf.read_json(CALIBRATION)


def test_committed_table_is_regenerated_from_its_inputs() -> None:
    assert pv.validation_markdown(_calibration()) == TABLE.read_text(encoding="utf-8")


def test_every_projection_is_the_closed_form_of_the_roofline() -> None:
    cal = _calibration()
    host = cal["host"]
    base = card_for(host["card"])
    timed = cal["counts"]["x".join(str(v) for v in cal["timed_input_hw"])]
    for timing in pv.published_timings():
        c = cal["counts"][f"{timing.input_hw[0]}x{timing.input_hw[1]}"]
        scale = 0.5 if timing.dtype == "fp16" else 1.0
        target = card_for(timing.card, timing.dtype)
        for threads in pv.CALIBRATION_THREADS:
            peak_here = base.peak_flops_per_s * threads / host["cores"]
            busy = min(cal["times_s"][str(threads)]) - timed["operators"] * host["op_overhead_s"]
            e_c = timed["flops"] / peak_here / busy
            expected = (
                max(
                    c["flops"] / (target.peak_flops_per_s * e_c),
                    (c["bytes_read"] + c["bytes_written"]) * scale / target.bandwidth_bytes_per_s,
                )
                + c["operators"] * target.op_overhead_s
            )
            got, _ = pv.projected_s(cal, timing, threads)
            assert got == pytest.approx(expected, rel=1e-12), (timing.key, threads)


def test_published_numbers_come_from_the_published_file_only() -> None:
    timings = pv.published_timings()
    assert len(timings) >= 3
    assert all(t.url and t.looked_up and t.source for t in timings)
    source = (REPO / "gocfdr_des" / "perception" / "projection_validation.py").read_text()
    table = TABLE.read_text(encoding="utf-8")
    rows = [line for line in table.splitlines() if line.startswith("| ")][1:]  # no header
    rows = rows[: len(timings)]
    for timing, row in zip(timings, rows, strict=True):
        assert re.search(rf"\b{re.escape(f'{timing.published_ms:g}')}\b", row)
        assert f"{timing.published_ms:g}" not in source  # no published value typed in code
    data = REPO / "gocfdr_des" / "perception" / "data" / "published_timings.yaml"
    assert "PUBLISHED" in data.read_text(encoding="utf-8").splitlines()[0]


def test_ratios_in_the_table_are_projected_over_published() -> None:
    cal = _calibration()
    rows = pv.validation_rows(cal, pv.published_timings())
    for row in rows:
        for threads in pv.CALIBRATION_THREADS:
            assert row.ratio(threads) == pytest.approx(
                row.projected_s[threads] * 1e3 / row.timing.published_ms
            )
    table = TABLE.read_text(encoding="utf-8")
    for row in rows:
        assert f"| {row.ratio(1):.2f} | {row.ratio(2):.2f} |" in table


def test_cost_network_has_the_published_cost_and_the_calibration_counts() -> None:
    torch = pytest.importorskip("torch")
    from gocfdr_des.perception.flops import count_torch
    from gocfdr_des.perception.yolo_cost import Yolo11SegCost, parameter_count

    net = Yolo11SegCost().eval()
    network = pv.published_document()["network"]
    assert parameter_count(net) == pytest.approx(network["published_parameters"], rel=0.02)
    x = torch.zeros(1, 3, 640, 640)
    with torch.inference_mode():
        count, _ = count_torch("segmentation", lambda: net(x))
    low, high = sorted(
        [network["published_gflops_at_640"], network["published_gflops_at_640_other"]]
    )
    assert low * 0.98 <= count.flops / 1e9 <= high
    committed = _calibration()["counts"]["640x640"]
    assert committed["flops"] == count.flops
    assert committed["operators"] == count.operators
    assert committed["bytes_read"] + committed["bytes_written"] == count.bytes_moved


def test_validate_command_writes_the_table(tmp_path: Path) -> None:
    from gocfdr_des.cli import main

    out = tmp_path / "v.md"
    argv = ["profile", "--validate", "--calibration", str(CALIBRATION), "--out", str(out)]
    assert main(argv) == 0
    assert out.read_text(encoding="utf-8") == TABLE.read_text(encoding="utf-8")
    missing = ["profile", "--validate", "--calibration", str(tmp_path / "no.json")]
    assert main([*missing, "--out", str(out)]) == 2


def test_a_projected_profile_carries_the_validated_error(tmp_path: Path) -> None:
    """The error a projection carries is the validation table's ratios, their range and the
    factor it spans either way (1 thread's calibration, the table's first ratio column)."""
    from gocfdr_des.perception.projection import reproject_shipped

    error = pv.validated_error(CALIBRATION)
    rows = pv.validation_rows(pf.read_json(CALIBRATION), pv.published_timings())
    ratios = [row.ratio(pv.CALIBRATION_THREADS[0]) for row in rows]
    assert error["ratio_range"] == [round(min(ratios), 4), round(max(ratios), 4)]
    assert error["factor"] == pytest.approx(max(max(ratios), 1 / min(ratios)), rel=1e-2)
    docs = reproject_shipped(REPO / "scenarios" / "profiles", tmp_path, calibration=CALIBRATION)
    for folder, doc in docs.items():
        assert doc["validated_error"] == error
        assert "Validated error" in (tmp_path / folder / pf.PROFILE_YAML).read_text()
