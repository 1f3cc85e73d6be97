"""A user's segmentation network as an ONNX file, run with ONNX Runtime in the pipeline.

The contract (what ``gocfdr profile --segmentation my.onnx`` needs of the file):

- one input ``(1, C, H, W)`` float32 with a fixed size: the frame is area-averaged to
  ``H x W`` and its channels are those ``gocfdr.input_channels`` lists, in order, from
  ``rgb`` (3 channels, / 255), ``depth`` (1 channel, metres / ``gocfdr.depth_scale_m``)
  and ``xy`` (2 channels, pixel coordinates in [-1, 1]); default ``rgb,depth,xy``, the
  shipped SegNet's input (:func:`~gocfdr_des.perception.segnet.frame_tensor`);
- one output ``(1, K, h, w)``: per-pixel class logits, class 0 the background and class
  ``k`` the scene-graph node ``gocfdr.classes[k - 1]`` (a JSON list of node names; the
  masks are bilinearly resized to the frame);
- the metadata properties above (``onnx.helper.set_model_props``); ``gocfdr.min_pixels``
  (default 20, the SegNet's) is the smallest instance kept.

An instance-segmentation export with boxes and mask prototypes (YOLO11n-seg's) needs a
wrapper that writes per-pixel class logits. Its work is counted from the graph
(:func:`graph_count`, onnx-tool's per-node multiply-accumulates after shape inference, two
FLOPs each, and the bytes of every node's inputs and outputs), so the profile needs no
torch model; the pre- and post-processing around the session is counted as the torch
stages are (:func:`~gocfdr_des.perception.flops.count_torch`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gocfdr_des.errors import ScenarioError
from gocfdr_des.perception.flops import GRAPH_METHOD, StageCount, count_torch
from gocfdr_des.perception.types import InstanceMasks

__all__ = [
    "CHANNEL_WIDTHS",
    "GRAPH_METHOD",
    "OnnxSegmenter",
    "graph_count",
    "load_onnx_segmenter",
    "onnx_available",
]

CHANNEL_WIDTHS = {"rgb": 3, "depth": 1, "xy": 2}
"""The input channel groups a segmentation ONNX file may ask for, and their widths."""
INSTALL_HINT = "ONNX Runtime is not installed: make setup (onnxruntime, onnx, onnx-tool)"


def onnx_available() -> bool:
    """Whether ONNX Runtime, onnx and onnx-tool are importable."""
    import importlib.util

    return all(importlib.util.find_spec(m) for m in ("onnxruntime", "onnx", "onnx_tool"))


@dataclass(frozen=True)
class SegmentationContract:
    """What the file's metadata says of its input and classes."""

    channels: tuple[str, ...]
    classes: tuple[str, ...]
    depth_scale_m: float
    min_pixels: int
    height_px: int
    width_px: int


def _contract(model: Any, path: Path) -> SegmentationContract:
    """The checked contract of a loaded ``onnx.ModelProto`` (module doc)."""
    props = {p.key: p.value for p in model.metadata_props}
    where = f"{path.name}: metadata"

    def fail(message: str) -> ScenarioError:
        return ScenarioError(f"{where}: {message}", path="--segmentation")

    try:
        classes = json.loads(props.get("gocfdr.classes", "null"))
    except json.JSONDecodeError:
        raise fail("gocfdr.classes is not JSON (a list of node names)") from None
    if not (isinstance(classes, list) and classes and all(isinstance(c, str) for c in classes)):
        raise fail("gocfdr.classes must be a JSON list of node names (class k = entry k - 1)")
    channels = tuple(props.get("gocfdr.input_channels", "rgb,depth,xy").split(","))
    unknown = [c for c in channels if c not in CHANNEL_WIDTHS]
    if unknown or len(set(channels)) != len(channels):
        raise fail(f"gocfdr.input_channels {channels} must name each of rgb, depth, xy once")
    try:
        depth_scale_m = float(props.get("gocfdr.depth_scale_m", "4.0"))
        min_pixels = int(props.get("gocfdr.min_pixels", "20"))
    except ValueError:
        raise fail("gocfdr.depth_scale_m and gocfdr.min_pixels must be numbers") from None
    if not (depth_scale_m > 0 and min_pixels >= 1):
        raise fail("gocfdr.depth_scale_m must be > 0 and gocfdr.min_pixels >= 1")
    height_px, width_px = _input_size(model, sum(CHANNEL_WIDTHS[c] for c in channels), fail)
    return SegmentationContract(
        channels, tuple(classes), depth_scale_m, min_pixels, height_px, width_px
    )


def _input_size(model: Any, width: int, fail) -> tuple[int, int]:
    graph = model.graph
    initial = {t.name for t in graph.initializer}
    inputs = [i for i in graph.input if i.name not in initial]
    if len(inputs) != 1 or len(graph.output) != 1:
        raise fail(f"needs one input and one output, has {len(inputs)} and {len(graph.output)}")
    dims = [d.dim_value if d.HasField("dim_value") else None for d in _dims(inputs[0])]
    if len(dims) != 4 or None in dims or dims[0] != 1 or dims[1] != width:
        raise fail(
            f"input {inputs[0].name!r} has shape {dims}; it must be fixed (1, {width}, H, W) "
            "for the channels gocfdr.input_channels names"
        )
    return int(dims[2]), int(dims[3])


def _dims(value_info: Any) -> list[Any]:
    return list(value_info.type.tensor_type.shape.dim)


class OnnxSegmenter:
    """:class:`~gocfdr_des.perception.pipeline.Segmenter` of an ONNX file on ONNX Runtime."""

    def __init__(self, path: Path, session: Any, contract: SegmentationContract) -> None:
        self.path = path
        self.session = session
        self.contract = contract
        self.input_name = session.get_inputs()[0].name
        self._graph: StageCount | None = None

    def _input(self, rgb: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
        """The frame as the contract's input: the SegNet's input tensor
        (:func:`~gocfdr_des.perception.segnet.frame_tensor`: RGB, depth, pixel coordinates
        at the contract's size), its channel groups in the contract's order."""
        import torch

        from gocfdr_des.perception.segnet import frame_tensor

        x = frame_tensor(rgb, depth_m, self.contract)
        parts = {"rgb": x[:, :3], "depth": x[:, 3:4], "xy": x[:, 4:6]}
        return torch.cat([parts[name] for name in self.contract.channels], dim=1).numpy()

    def segment(self, rgb: np.ndarray, depth_m: np.ndarray) -> InstanceMasks:
        """Instance masks of one frame at the frame's resolution (as the SegNet's)."""
        import torch
        import torch.nn.functional as F

        from gocfdr_des.perception.segnet import masks_from_logits

        (out,) = self.session.run(None, {self.input_name: self._input(rgb, depth_m)})
        logits = torch.from_numpy(np.asarray(out, dtype=np.float32))
        if logits.ndim != 4 or logits.shape[1] != len(self.contract.classes) + 1:
            raise ScenarioError(
                f"{self.path.name}: output shape {tuple(logits.shape)} is not (1, "
                f"{len(self.contract.classes) + 1}, h, w) for its {len(self.contract.classes)} "
                "classes and the background",
                path="--segmentation",
            )
        logits = F.interpolate(logits, size=rgb.shape[:2], mode="bilinear", align_corners=False)
        return masks_from_logits(logits[0], self.contract.classes, self.contract.min_pixels)

    def counted_segment(
        self, rgb: np.ndarray, depth_m: np.ndarray
    ) -> tuple[StageCount, InstanceMasks]:
        """The stage's work (the graph's count plus the torch pre/post-processing) and its
        masks; the graph is counted once."""
        around, masks = count_torch("segmentation", lambda: self.segment(rgb, depth_m))
        if self._graph is None:
            self._graph = graph_count(self.path, self._input(rgb, depth_m))
        g = self._graph
        count = StageCount(
            "segmentation",
            g.flops + around.flops,
            g.bytes_read + around.bytes_read,
            g.bytes_written + around.bytes_written,
            g.operators + around.operators,
            f"{GRAPH_METHOD}; around it {around.method}",
        )
        return count, masks


def graph_count(path: Path, example: np.ndarray) -> StageCount:
    """FLOPs (2 per multiply-accumulate), bytes and operators of one run of the graph at
    ``example``'s shape: onnx-tool's shape inference and per-node MACs; bytes are each
    node's input tensors (weights included) read and output tensors written."""
    import onnx_tool

    model = onnx_tool.Model(str(path))
    graph = model.graph
    name = next(iter(graph.input))
    graph.shape_infer({name: example})
    graph.profile()
    read = written = 0.0
    for node in graph.nodemap.values():
        read += sum(graph.tensormap[t].get_memsize() for t in node.input if t in graph.tensormap)
        written += sum(
            graph.tensormap[t].get_memsize() for t in node.output if t in graph.tensormap
        )
    macs = float(sum(graph.macs))
    return StageCount("segmentation", 2 * macs, read, written, len(graph.nodemap), GRAPH_METHOD)


def load_onnx_segmenter(path: Path, device: str = "cpu") -> OnnxSegmenter:
    """The checked ONNX file ``path`` on ONNX Runtime (CUDA when ``device`` is cuda)."""
    if not onnx_available():
        raise ScenarioError(INSTALL_HINT, path="--segmentation")
    import onnx
    import onnxruntime as ort

    from gocfdr_des.safe_read import MAX_WEIGHTS_BYTES, check_file

    path = Path(path)
    try:
        check_file(path, MAX_WEIGHTS_BYTES, "segmentation ONNX")
    except ScenarioError as exc:
        raise ScenarioError(str(exc), path="--segmentation") from None
    try:
        model = onnx.load(str(path))
    except Exception:  # a protobuf decode error names no value worth showing
        raise ScenarioError(
            f"{path.name} is not an ONNX model (onnx.load failed)", path="--segmentation"
        ) from None
    contract = _contract(model, path)
    providers = ["CPUExecutionProvider"]
    if device == "cuda":
        if "CUDAExecutionProvider" not in ort.get_available_providers():
            raise ScenarioError(
                "ONNX Runtime has no CUDA provider here (install onnxruntime-gpu)",
                path="--device",
            )
        providers.insert(0, "CUDAExecutionProvider")
    options = ort.SessionOptions()
    options.intra_op_num_threads = _torch_threads()
    session = ort.InferenceSession(model.SerializeToString(), options, providers=providers)
    return OnnxSegmenter(path, session, contract)


def _torch_threads() -> int:
    """ONNX Runtime uses the profile's torch thread count, so the stages compare."""
    import torch

    return int(torch.get_num_threads())
