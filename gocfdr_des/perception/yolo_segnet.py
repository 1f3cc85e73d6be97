"""A semantic segmentation network of YOLO11n-seg's cost, trained here as the SegNet.

The trunk is YOLO11n-seg's backbone and FPN/PAN neck (:class:`.yolo_cost.Yolo11SegCost`'s
layers, ``ultralytics/cfg/models/11/yolo11-seg.yaml`` at the ``n`` scale), with a first
convolution that takes the SegNet's six input channels (RGB, depth, pixel coordinates).
The head writes per-pixel class logits where YOLO11n-seg writes boxes, classes and mask
coefficients: per pyramid level one branch of the shape of YOLO's box branch
(3x3, 3x3, 1x1 convolutions) to 64 channels, the three levels summed at stride 8, then
YOLO's mask-prototype decoder (3x3 convolution, 2x transposed convolution, 3x3, 1x1) to
the classes at stride 4, bilinearly resized to the input. Batch norm is folded (biased
convolutions, as a deployed YOLO runs).

Its parameters and FLOPs at 640 x 640 are within 20 % of YOLO11n-seg's published 2.9 M and
9.7-10.4 GFLOPs; ``tests/perception/test_yolo_segnet.py`` pins both with
:func:`.flops.count_torch`.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from gocfdr_des.perception.yolo_cost import Conv, Yolo11Trunk

__all__ = ["YoloSegNet"]

LATERAL_CHANNELS = 64
"""Channels of each level's branch and of the prototype decoder (YOLO11n-seg: 64)."""


def _lateral(c_in: int) -> nn.Sequential:
    """One level's branch: YOLO's box-branch shape, to :data:`LATERAL_CHANNELS`."""
    return nn.Sequential(
        Conv(c_in, LATERAL_CHANNELS, 3),
        Conv(LATERAL_CHANNELS, LATERAL_CHANNELS, 3),
        nn.Conv2d(LATERAL_CHANNELS, LATERAL_CHANNELS, 1),
    )


class YoloSegNet(nn.Module):
    """(B, in_channels, H, W) -> (B, n_classes, H, W) logits; H and W multiples of 32."""

    def __init__(self, n_classes: int, in_channels: int = 6) -> None:
        super().__init__()
        self.trunk = Yolo11Trunk(in_channels)
        self.lateral = nn.ModuleList(_lateral(c) for c in (64, 128, 256))
        c = LATERAL_CHANNELS
        self.decoder = nn.Sequential(
            Conv(c, c, 3),
            nn.ConvTranspose2d(c, c, 2, 2, 0, bias=True),
            Conv(c, c, 3),
            nn.Conv2d(c, n_classes, 1),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        levels = self.trunk(x)
        fused = self.lateral[0](levels[0])
        for lateral, feature in zip(self.lateral[1:], levels[1:], strict=True):
            fused = fused + F.interpolate(lateral(feature), size=fused.shape[-2:], mode="nearest")
        logits = self.decoder(fused)
        return F.interpolate(logits, size=x.shape[-2:], mode="bilinear", align_corners=False)
