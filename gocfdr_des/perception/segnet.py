"""Instance segmentation of RGB-D frames: a small U-Net in plain torch (paper Sec. III-B).

The paper segments each frame with an instance-segmentation network before back-projecting
the masks. Here the nodes of a factory scene are unique within it (one ``table``, one
``left`` robot, one ``red_workpiece``...), so instance segmentation reduces to per-pixel
classification over the vocabulary of node names of the three scenes plus background:
class ``c > 0`` *is* the instance ``classes[c - 1]``.

Network (Ronneberger et al., U-Net, 2015, reduced): the frame is area-downsampled to the
net's resolution (160 x 120 by default) and fed as six channels, RGB in [0, 1], depth
divided by :attr:`SegNetConfig.depth_scale_m` (0 stays 0 = no return) and the normalised
pixel coordinates (CoordConv, Liu et al. 2018: the ``left`` and ``right`` robots look alike,
their place in the image tells them apart). Each level is two 3x3 conv + BatchNorm + ReLU
blocks, 2x2 max-pool down, nearest-neighbour 2x up with skip concatenation, a 1x1 head.
The logits are bilinearly upsampled to the frame's resolution; the arg-max gives the masks
and each instance's score is the mean soft-max probability of its class over its pixels.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Protocol

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from gocfdr_des.perception.types import InstanceMasks

__all__ = [
    "SEG_ARCHS",
    "SegNet",
    "SegNetConfig",
    "UNet",
    "build_segmentation_net",
    "frame_tensor",
    "init_weights",
    "masks_from_logits",
]


@dataclass(frozen=True)
class SegNetConfig:
    """Architecture and preprocessing of :class:`SegNet`.

    Attributes:
        classes: Node names; network class ``c`` (1-based) is ``classes[c - 1]``, 0 background.
        kinds: Node kind of each class (``object``, ``robot``, ``container``, ``support``,
            ``human``), for the per-kind IoU.
        width_px, height_px: The net's input resolution (frames are area-downsampled to it).
        channels: Feature channels per U-Net level (each level halves the resolution).
        arch: ``unet`` (:class:`UNet`, the levels ``channels``) or ``yolo11n``
            (:class:`~gocfdr_des.perception.yolo_segnet.YoloSegNet`, YOLO11n-seg's cost;
            ``channels`` unused, the resolution a multiple of 32).
        depth_scale_m: Depth is divided by this (metres) before it enters the net.
        min_pixels: An instance needs at least this many pixels at the frame's resolution.
    """

    classes: tuple[str, ...]
    kinds: tuple[str, ...]
    width_px: int = 160
    height_px: int = 120
    channels: tuple[int, ...] = (12, 24, 48, 64)
    depth_scale_m: float = 4.0
    min_pixels: int = 20
    arch: str = "unet"

    def __post_init__(self) -> None:
        if self.arch not in SEG_ARCHS:
            raise ValueError(f"SegNetConfig.arch {self.arch!r} must be one of {SEG_ARCHS}")
        if len(self.kinds) != len(self.classes):
            raise ValueError(
                f"SegNetConfig.kinds has {len(self.kinds)} entries, classes {len(self.classes)}"
            )
        if len(set(self.classes)) != len(self.classes):
            raise ValueError("SegNetConfig.classes must be unique node names")
        stride = 2 ** (len(self.channels) - 1) if self.arch == "unet" else YOLO_STRIDE
        if self.width_px % stride or self.height_px % stride:
            rule = "2 ** (levels - 1), levels = len(channels)" if self.arch == "unet" else "yolo11n"
            raise ValueError(
                f"SegNetConfig resolution {self.width_px}x{self.height_px} must be divisible "
                f"by {stride} ({rule})"
            )

    @property
    def n_classes(self) -> int:
        """Output classes: the node names plus background."""
        return len(self.classes) + 1

    def to_dict(self) -> dict:
        """JSON-able form (lists instead of tuples)."""
        d = asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}

    @classmethod
    def from_dict(cls, d: dict) -> SegNetConfig:
        """Inverse of :meth:`to_dict`."""
        tuples = ("classes", "kinds", "channels")
        return cls(**{k: tuple(v) if k in tuples else v for k, v in d.items()})


IN_CHANNELS = 6
"""RGB, normalised depth and the two pixel-coordinate channels."""
SEG_ARCHS = ("unet", "yolo11n")
"""The segmentation architectures (``SegNetConfig.arch``)."""
YOLO_STRIDE = 32


def build_segmentation_net(config: SegNetConfig) -> nn.Module:
    """The untrained network of ``config.arch``."""
    if config.arch == "yolo11n":
        from gocfdr_des.perception.yolo_segnet import YoloSegNet

        return YoloSegNet(config.n_classes, IN_CHANNELS)
    return UNet(config.n_classes, config.channels)


def _block(c_in: int, c_out: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(c_in, c_out, 3, padding=1, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
        nn.Conv2d(c_out, c_out, 3, padding=1, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
    )


class UNet(nn.Module):
    """U-Net with ``len(channels)`` levels, mapping (B, 6, H, W) to (B, n_classes, H, W)."""

    def __init__(self, n_classes: int, channels: Sequence[int]) -> None:
        super().__init__()
        chans = list(channels)
        self.down = nn.ModuleList()
        c_prev = IN_CHANNELS
        for c in chans:
            self.down.append(_block(c_prev, c))
            c_prev = c
        self.up = nn.ModuleList(
            _block(chans[k + 1] + chans[k], chans[k]) for k in reversed(range(len(chans) - 1))
        )
        self.head = nn.Conv2d(chans[0], n_classes, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        skips = []
        for k, block in enumerate(self.down):
            if k:
                x = F.max_pool2d(x, 2)
            x = block(x)
            skips.append(x)
        skips.pop()
        for block in self.up:
            x = F.interpolate(x, scale_factor=2.0, mode="nearest")
            x = block(torch.cat([x, skips.pop()], dim=1))
        return self.head(x)


def init_weights(module: nn.Module, generator: torch.Generator) -> None:
    """Re-initialise every conv / linear weight (Kaiming-uniform, He et al. 2015) from
    ``generator`` and zero the biases, so that the init depends on a named seed stream only,
    never on torch's global RNG."""
    for m in module.modules():
        if isinstance(m, (nn.Conv1d, nn.Conv2d, nn.Linear)):
            nn.init.kaiming_uniform_(m.weight, nonlinearity="relu", generator=generator)
            if m.bias is not None:
                nn.init.zeros_(m.bias)


class InputSize(Protocol):
    """What :func:`frame_tensor` reads of a net's configuration (a :class:`SegNetConfig`, or
    an ONNX file's contract)."""

    width_px: int
    height_px: int
    depth_scale_m: float


def frame_tensor(rgb: np.ndarray, depth_m: np.ndarray, config: InputSize) -> torch.Tensor:
    """The (1, 6, h, w) float32 input of one frame at the net's resolution.

    RGB and depth are area-averaged down to ``config.width_px x config.height_px``; the
    coordinate channels run from -1 (left / top) to 1 (right / bottom).
    """
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"rgb must be uint8 (H, W, 3), got {rgb.dtype} {rgb.shape}")
    if depth_m.shape != rgb.shape[:2]:
        raise ValueError(f"depth_m shape {depth_m.shape} does not match rgb {rgb.shape[:2]}")
    x = torch.cat(
        [
            torch.from_numpy(np.ascontiguousarray(rgb)).permute(2, 0, 1).float() / 255.0,
            torch.from_numpy(depth_m.astype(np.float32))[None] / config.depth_scale_m,
        ]
    )[None]
    size = (config.height_px, config.width_px)
    if x.shape[-2:] != size:
        x = F.interpolate(x, size=size, mode="area")
    return torch.cat([x, coord_channels(config.height_px, config.width_px)[None]], dim=1)


def coord_channels(height_px: int, width_px: int) -> torch.Tensor:
    """(2, H, W): normalised x and y pixel coordinates in [-1, 1]."""
    ys = torch.linspace(-1.0, 1.0, height_px)
    xs = torch.linspace(-1.0, 1.0, width_px)
    gy, gx = torch.meshgrid(ys, xs, indexing="ij")
    return torch.stack([gx, gy])


class SegNet:
    """Inference wrapper: a trained :class:`UNet` and its :class:`SegNetConfig`."""

    def __init__(self, net: UNet, config: SegNetConfig, device: str = "cpu") -> None:
        self.net = net.to(device).eval()
        self.config = config
        self.device = device

    @torch.no_grad()
    def logits(self, rgb: np.ndarray, depth_m: np.ndarray) -> torch.Tensor:
        """(n_classes, H, W) logits at the frame's resolution."""
        x = frame_tensor(rgb, depth_m, self.config).to(self.device)
        out = self.net(x)
        return F.interpolate(out, size=rgb.shape[:2], mode="bilinear", align_corners=False)[0]

    @torch.no_grad()
    def segment(self, rgb: np.ndarray, depth_m: np.ndarray) -> InstanceMasks:
        """Instance masks of one frame (uint8 RGB, float32 depth in metres, 0 = no return).

        The frame is downsampled to the net's resolution; the masks come back at the frame's.
        Instances are the classes with at least ``config.min_pixels`` pixels, in class order.
        """
        return masks_from_logits(
            self.logits(rgb, depth_m), self.config.classes, self.config.min_pixels
        )


def masks_from_logits(
    logits: torch.Tensor, classes: Sequence[str], min_pixels: int
) -> InstanceMasks:
    """Instance masks from ``(K, H, W)`` class logits (class 0 the background, class ``k``
    the node ``classes[k - 1]``): each pixel's most probable class; the classes with at
    least ``min_pixels`` pixels are the instances, in class order, each scored by its
    pixels' mean probability."""
    n_classes = len(classes) + 1
    prob = torch.softmax(logits, dim=0)
    best_p, cls = prob.max(dim=0)
    cls_np = cls.cpu().numpy()
    counts = np.bincount(cls_np.ravel(), minlength=n_classes)
    present = [c for c in range(1, n_classes) if counts[c] >= min_pixels]
    lut = np.zeros(n_classes, dtype=np.int32)
    lut[present] = np.arange(1, len(present) + 1, dtype=np.int32)
    ids = lut[cls_np]
    sums = torch.zeros(n_classes, dtype=torch.float64, device=best_p.device)
    sums.index_add_(0, cls.ravel(), best_p.ravel().double())
    mean_p = (sums.cpu().numpy() / np.maximum(counts, 1)).astype(np.float32)
    return InstanceMasks(
        ids=ids,
        labels=tuple(classes[c - 1] for c in present),
        scores=mean_p[present].astype(np.float32),
    )
