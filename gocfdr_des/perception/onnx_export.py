"""The shipped SegNet as an ONNX file of the contract :mod:`.onnx_segmenter` reads.

``gocfdr perception export-onnx`` writes it: the U-Net traced at its input size by torch's
TorchScript-based exporter (opset 17; torch's newer ``torch.export`` path needs onnxscript,
which the lock leaves out), with the metadata a user's file carries too
(``gocfdr.classes``, ``gocfdr.input_channels``, ``gocfdr.depth_scale_m``,
``gocfdr.min_pixels``). ``gocfdr profile --segmentation`` then runs it on ONNX Runtime like
any user's network; the test of this module checks that it segments as the torch SegNet.
"""

from __future__ import annotations

import io
import json
import warnings
from pathlib import Path

from gocfdr_des.perception.segnet import SegNet

__all__ = ["ONNX_OPSET", "export_segnet"]

ONNX_OPSET = 17


def export_segnet(segnet: SegNet, path: Path) -> Path:
    """Write ``segnet`` as the ONNX file ``path`` (atomically); returns ``path``."""
    import onnx
    import torch

    cfg = segnet.config
    example = torch.zeros(1, 6, cfg.height_px, cfg.width_px)
    buffer = io.BytesIO()
    net = segnet.net.to("cpu").eval()
    with warnings.catch_warnings(), torch.no_grad():
        warnings.simplefilter("ignore")  # the exporter's deprecation notice of this path
        torch.onnx.export(
            net,
            (example,),
            buffer,
            input_names=["frame"],
            output_names=["logits"],
            opset_version=ONNX_OPSET,
            dynamo=False,
        )
    model = onnx.load_from_string(buffer.getvalue())
    onnx.helper.set_model_props(
        model,
        {
            "gocfdr.classes": json.dumps(list(cfg.classes)),
            "gocfdr.input_channels": "rgb,depth,xy",
            "gocfdr.depth_scale_m": repr(float(cfg.depth_scale_m)),
            "gocfdr.min_pixels": str(int(cfg.min_pixels)),
        },
    )
    onnx.checker.check_model(model)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(model.SerializeToString())
    tmp.replace(path)
    return path
