"""The segmentation network of YOLO11n-seg's cost: its parameters and FLOPs against the
published YOLO11n-seg figures, its output, and a training run through the CLI that loads,
segments and exports as the U-Net's does."""

from __future__ import annotations

import pytest

torch = pytest.importorskip("torch")

from nets_synth import write_synthetic_dataset  # noqa: E402

from gocfdr_des.cli import main  # noqa: E402
from gocfdr_des.perception import projection_validation as pv  # noqa: E402
from gocfdr_des.perception.flops import count_torch  # noqa: E402
from gocfdr_des.perception.netdata import load_frame, split_ids  # noqa: E402
from gocfdr_des.perception.weights import load_segnet  # noqa: E402
from gocfdr_des.perception.yolo_cost import parameter_count  # noqa: E402
from gocfdr_des.perception.yolo_segnet import YoloSegNet  # noqa: E402

MARGIN = 0.20
"""The issue's rule for "a network of the same cost": within 20 % of YOLO11n-seg's."""


def test_parameters_and_flops_are_within_20_percent_of_yolo11n_seg() -> None:
    network = pv.published_document()["network"]
    net = YoloSegNet(20).eval()
    params = parameter_count(net)
    assert abs(params / network["published_parameters"] - 1) <= MARGIN
    with torch.inference_mode():
        count, out = count_torch("segmentation", lambda: net(torch.zeros(1, 6, 640, 640)))
    gflops = count.flops / 1e9
    for published in (network["published_gflops_at_640"], network["published_gflops_at_640_other"]):
        assert abs(gflops / published - 1) <= MARGIN
    assert out.shape == (1, 20, 640, 640)


def test_the_output_has_the_input_size_at_a_non_square_multiple_of_32() -> None:
    with torch.inference_mode():
        out = YoloSegNet(5).eval()(torch.zeros(2, 6, 224, 320))
    assert out.shape == (2, 5, 224, 320)


@pytest.mark.slow
def test_cli_trains_it_and_the_weights_segment_and_export(tmp_path, capsys) -> None:
    data = write_synthetic_dataset(tmp_path / "data", frames=8)
    run = tmp_path / "run"
    argv = ["perception", "train", "--data", str(data), "--out", str(run), "--net", "seg"]
    argv += ["--seg-arch", "yolo11n", "--seg-input", "64x64", "--epochs", "1"]
    assert main([*argv, "--threads", "1", "--max-frames", "4"]) == 0
    segnet = load_segnet(run / "segnet.pt")
    assert segnet.config.arch == "yolo11n" and isinstance(segnet.net, YoloSegNet)
    frame = load_frame(data, split_ids(data, "test")[0])
    masks = segnet.segment(frame.rgb, frame.depth_m)
    assert masks.ids.shape == frame.depth_m.shape
    pytest.importorskip("onnx")
    out = tmp_path / "seg.onnx"
    assert main(["perception", "export-onnx", "--weights", str(run), "--out", str(out)]) == 0


def test_cli_refuses_an_input_size_the_architecture_cannot_take(tmp_path, capsys) -> None:
    argv = ["perception", "train", "--data", str(tmp_path), "--out", str(tmp_path / "r")]
    assert main([*argv, "--seg-arch", "yolo11n", "--seg-input", "320x240"]) == 2
    err = capsys.readouterr().err
    assert "--seg-input" in err and "multiples of 32" in err
