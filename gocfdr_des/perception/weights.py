"""Saving and loading the perception networks' weights (``models/perception/*.pt``).

A weights file is a ``torch.save`` dict ``{"format": 1, "net": "segnet" | "sgnet",
"config": <the net's config as JSON-able dict>, "state_dict": ..., "train": <summary>}``
that ``torch.load(..., weights_only=True)`` reads (tensors and plain containers only). The
training summary holds ``frame_resolution``, ``[width, height]`` in pixels of the frames the
net was trained on (the SegNet's input resolution, ``config``, is what they were
downsampled to).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from gocfdr_des.errors import ScenarioError
from gocfdr_des.perception.segnet import SegNet, SegNetConfig, build_segmentation_net
from gocfdr_des.perception.sgnet import SceneGraphNet, SGModel, SGNetConfig
from gocfdr_des.safe_read import (
    MAX_DOCUMENT_BYTES,
    MAX_WEIGHTS_BYTES,
    check_file,
    read_json_limited,
    unreadable_format,
)
from gocfdr_des.scenario.detection_schema import COMMITTED_WEIGHTS_DIR

__all__ = [
    "DEFAULT_WEIGHTS_DIR",
    "load_segnet",
    "load_sgnet",
    "read_weights",
    "save_weights",
    "trained_resolution",
]

DEFAULT_WEIGHTS_DIR = COMMITTED_WEIGHTS_DIR
"""The committed weights (``segnet.pt``, ``sgnet.pt``) of a source checkout."""
_FORMAT = 1
_NETS = ("segnet", "sgnet")  # the nets a weights file of this tool may hold


def save_weights(
    path: Path,
    net: str,
    model: torch.nn.Module,
    config: SegNetConfig | SGNetConfig,
    train: dict[str, Any] | None = None,
) -> None:
    """Write ``model``'s state dict with its config (atomically: temp file, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": _FORMAT,
        "net": net,
        "config": config.to_dict(),
        "state_dict": {k: v.detach().cpu().clone() for k, v in model.state_dict().items()},
        "train": train or {},
    }
    tmp = path.with_suffix(path.suffix + ".tmp")
    torch.save(payload, tmp)
    tmp.replace(path)


def read_weights(path: Path, net: str) -> dict[str, Any]:
    """The payload of weights file ``path``, which must hold the net ``net``."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no weights file (train with `gocfdr perception train`)")
    check_file(path, MAX_WEIGHTS_BYTES, "weights")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception:  # torch raises several unrelated types (unpickling, zip, EOF ...)
        raise unreadable_format(path, "weights", "PyTorch weights file") from None
    if not isinstance(payload, dict):
        raise ScenarioError(
            "weights file holds no weights of this tool (not a mapping)", source=str(path)
        )
    held, version = payload.get("net"), payload.get("format")
    if version != _FORMAT or held != net:
        held_shown = repr(held) if held in _NETS else "no net of this tool"
        version_shown = version if isinstance(version, int) else "unknown"
        raise ScenarioError(
            f"holds net {held_shown} format {version_shown}; expected {net!r} format {_FORMAT}",
            source=str(path),
        )
    return payload


def load_segnet(path: Path | None = None, device: str = "cpu") -> SegNet:
    """The :class:`SegNet` of ``path`` (default: the committed ``segnet.pt``)."""
    payload = read_weights(path or DEFAULT_WEIGHTS_DIR / "segnet.pt", "segnet")
    config = SegNetConfig.from_dict(payload["config"])
    net = build_segmentation_net(config)
    net.load_state_dict(payload["state_dict"])
    return SegNet(net, config, device)


def load_sgnet(path: Path | None = None, device: str = "cpu") -> SceneGraphNet:
    """The :class:`SceneGraphNet` of ``path`` (default: the committed ``sgnet.pt``)."""
    payload = read_weights(path or DEFAULT_WEIGHTS_DIR / "sgnet.pt", "sgnet")
    config = SGNetConfig.from_dict(payload["config"])
    model = SGModel(config)
    model.load_state_dict(payload["state_dict"])
    return SceneGraphNet(model, config, device)


def _resolution(value: object) -> tuple[int, int] | None:
    """``(width, height)`` of a ``[width, height]`` pair of positive integers, else None."""
    pair = isinstance(value, list | tuple) and len(value) == 2
    if pair and all(isinstance(v, int) and not isinstance(v, bool) and v > 0 for v in value):
        return (value[0], value[1])
    return None


def trained_resolution(weights: Path = DEFAULT_WEIGHTS_DIR) -> tuple[int, int] | None:
    """``(width, height)`` in pixels of the frames the nets in folder ``weights`` were trained
    on, or None where nothing says.

    Read from ``frame_resolution`` in the training summary of ``segnet.pt`` (else
    ``sgnet.pt``). Weights written before that was recorded fall back to the dataset
    resolution of the folder's ``accuracy.json``: ``gocfdr perception publish`` writes it
    from the training dataset's test split (the committed weights: 320x240).
    """
    weights = Path(weights)
    for name in ("segnet", "sgnet"):
        path = weights / f"{name}.pt"
        if path.is_file():
            found = _resolution(read_weights(path, name).get("train", {}).get("frame_resolution"))
            if found is not None:
                return found
    accuracy = weights / "accuracy.json"
    if accuracy.is_file():
        try:
            dataset = read_json_limited(
                accuracy, MAX_DOCUMENT_BYTES, "accuracy", expect=dict, allow_non_finite=True
            ).get("dataset")
        except ValueError:  # a ScenarioError: not an accuracy file of this tool
            return None
        if isinstance(dataset, dict):
            return _resolution(dataset.get("resolution"))
    return None
