"""A convolutional network of the cost of YOLO11n-seg, for calibrating and validating the
perception roofline (:mod:`.projection_validation`); never trained, never used to segment.

The layer recipe is the one of the YOLO11 segmentation configuration at the ``n`` scale
(depth 0.50, width 0.25): ``ultralytics/cfg/models/11/yolo11-seg.yaml`` of
github.com/ultralytics/ultralytics, read 2026-12-24, with the block definitions of
``ultralytics/nn/modules/block.py`` and ``head.py`` (Conv, C3k2, C3k, SPPF, C2PSA / PSABlock /
Attention, Segment with its Proto). It is written here from that description, in the form
a deployment runs: batch norm folded into each convolution's bias (as ONNX and TensorRT
exports do), so a ``Conv`` is a biased ``Conv2d`` and a SiLU. Box decoding, NMS and mask
assembly are not part of it (post-processing).

At 640 x 640 it has about 2.9 M parameters and, counted with :func:`.flops.count_torch`,
about 10 GFLOPs (published for YOLO11n-seg: 2.9 M, 9.7-10.4 GFLOPs; see
``perception/data/published_timings.yaml``); the test of this module pins both.
"""

from __future__ import annotations

import torch
from torch import nn


class Conv(nn.Module):
    """Biased convolution and SiLU (batch norm folded in): YOLO's ``Conv``."""

    def __init__(self, c_in: int, c_out: int, k: int = 1, s: int = 1, g: int = 1,
                 act: bool = True) -> None:  # fmt: skip
        super().__init__()
        self.conv = nn.Conv2d(c_in, c_out, k, s, k // 2, groups=g, bias=True)
        self.act = nn.SiLU() if act else nn.Identity()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.act(self.conv(x))


class Bottleneck(nn.Module):
    """Two 3x3 convolutions with a residual add (channels ``c``, hidden ``c x e``)."""

    def __init__(self, c: int, e: float = 0.5) -> None:
        super().__init__()
        hidden = int(c * e)
        self.cv1 = Conv(c, hidden, 3)
        self.cv2 = Conv(hidden, c, 3)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x + self.cv2(self.cv1(x))


class C3k(nn.Module):
    """CSP block of two bottlenecks: ``cv3(cat(m(cv1 x), cv2 x))``."""

    def __init__(self, c: int) -> None:
        super().__init__()
        hidden = c // 2
        self.cv1 = Conv(c, hidden)
        self.cv2 = Conv(c, hidden)
        self.cv3 = Conv(2 * hidden, c)
        self.m = nn.Sequential(Bottleneck(hidden, 1.0), Bottleneck(hidden, 1.0))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.cv3(torch.cat([self.m(self.cv1(x)), self.cv2(x)], 1))


class C3k2(nn.Module):
    """The C2f split-and-concatenate block with one inner block (a bottleneck or a C3k)."""

    def __init__(self, c_in: int, c_out: int, c3k: bool, e: float = 0.5) -> None:
        super().__init__()
        self.c = int(c_out * e)
        self.cv1 = Conv(c_in, 2 * self.c)
        self.cv2 = Conv(3 * self.c, c_out)
        self.m = C3k(self.c) if c3k else Bottleneck(self.c)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        a, b = self.cv1(x).chunk(2, 1)
        return self.cv2(torch.cat([a, b, self.m(b)], 1))


class SPPF(nn.Module):
    """Spatial pyramid pooling, fast: three chained 5x5 max-pools."""

    def __init__(self, c_in: int, c_out: int) -> None:
        super().__init__()
        hidden = c_in // 2
        self.cv1 = Conv(c_in, hidden)
        self.cv2 = Conv(4 * hidden, c_out)
        self.pool = nn.MaxPool2d(5, 1, 2)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = [self.cv1(x)]
        for _ in range(3):
            y.append(self.pool(y[-1]))
        return self.cv2(torch.cat(y, 1))


class Attention(nn.Module):
    """Multi-head self-attention over the pixels, with a depthwise positional conv."""

    def __init__(self, dim: int, heads: int) -> None:
        super().__init__()
        self.heads = heads
        self.head_dim = dim // heads
        self.key_dim = self.head_dim // 2
        self.scale = self.key_dim**-0.5
        self.qkv = Conv(dim, dim + 2 * self.key_dim * heads, act=False)
        self.proj = Conv(dim, dim, act=False)
        self.pe = Conv(dim, dim, 3, g=dim, act=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b, c, h, w = x.shape
        qkv = self.qkv(x).view(b, self.heads, 2 * self.key_dim + self.head_dim, h * w)
        q, k, v = qkv.split([self.key_dim, self.key_dim, self.head_dim], dim=2)
        attn = ((q.transpose(-2, -1) @ k) * self.scale).softmax(dim=-1)
        out = (v @ attn.transpose(-2, -1)).view(b, c, h, w) + self.pe(v.reshape(b, c, h, w))
        return self.proj(out)


class C2PSA(nn.Module):
    """Half the channels through one attention + feed-forward block (PSABlock)."""

    def __init__(self, c: int) -> None:
        super().__init__()
        self.c = c // 2
        self.cv1 = Conv(c, 2 * self.c)
        self.cv2 = Conv(2 * self.c, c)
        self.attn = Attention(self.c, heads=self.c // 64)
        self.ffn = nn.Sequential(Conv(self.c, 2 * self.c), Conv(2 * self.c, self.c, act=False))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        a, b = self.cv1(x).split((self.c, self.c), 1)
        b = b + self.attn(b)
        b = b + self.ffn(b)
        return self.cv2(torch.cat([a, b], 1))


def _branch(c_in: int, hidden: int, c_out: int) -> nn.Sequential:
    return nn.Sequential(
        Conv(c_in, hidden, 3), Conv(hidden, hidden, 3), nn.Conv2d(hidden, c_out, 1)
    )


def _class_branch(c_in: int, hidden: int, classes: int) -> nn.Sequential:
    return nn.Sequential(
        Conv(c_in, c_in, 3, g=c_in), Conv(c_in, hidden),
        Conv(hidden, hidden, 3, g=hidden), Conv(hidden, hidden),
        nn.Conv2d(hidden, classes, 1),
    )  # fmt: skip


class SegmentHead(nn.Module):
    """Per level: box (4 x 16 DFL bins), class and mask-coefficient branches; the mask
    prototypes from the finest level (conv, 2x transposed conv, conv, conv)."""

    def __init__(self, channels: tuple[int, ...], classes: int = 80, masks: int = 32,
                 protos: int = 64) -> None:  # fmt: skip
        super().__init__()
        box = max(16, channels[0] // 4, 64)
        cls = max(channels[0], min(classes, 100))
        coef = max(channels[0] // 4, masks)
        self.box = nn.ModuleList(_branch(c, box, 64) for c in channels)
        self.cls = nn.ModuleList(_class_branch(c, cls, classes) for c in channels)
        self.coef = nn.ModuleList(_branch(c, coef, masks) for c in channels)
        self.proto = nn.Sequential(
            Conv(channels[0], protos, 3),
            nn.ConvTranspose2d(protos, protos, 2, 2, 0, bias=True),
            Conv(protos, protos, 3),
            Conv(protos, masks),
        )

    def forward(self, feats: list[torch.Tensor]) -> tuple[torch.Tensor, ...]:
        outs = [torch.cat([self.box[i](f), self.cls[i](f)], 1) for i, f in enumerate(feats)]
        coefs = torch.cat([self.coef[i](f).flatten(2) for i, f in enumerate(feats)], 2)
        return (*outs, coefs, self.proto(feats[0]))


class Yolo11Trunk(nn.Module):
    """YOLO11n-seg's backbone and FPN/PAN neck (module doc): (B, in_channels, H, W), H and
    W multiples of 32, to the three pyramid levels at strides 8, 16 and 32."""

    def __init__(self, in_channels: int = 3) -> None:
        super().__init__()
        self.stem = nn.Sequential(
            Conv(in_channels, 16, 3, 2), Conv(16, 32, 3, 2), C3k2(32, 64, False, 0.25)
        )
        self.p3 = nn.Sequential(Conv(64, 64, 3, 2), C3k2(64, 128, False, 0.25))
        self.p4 = nn.Sequential(Conv(128, 128, 3, 2), C3k2(128, 128, True))
        self.p5 = nn.Sequential(Conv(128, 256, 3, 2), C3k2(256, 256, True), SPPF(256, 256),
                                C2PSA(256))  # fmt: skip
        self.up = nn.Upsample(scale_factor=2.0, mode="nearest")
        self.top4 = C3k2(384, 128, False)
        self.top3 = C3k2(256, 64, False)
        self.down3 = Conv(64, 64, 3, 2)
        self.out4 = C3k2(192, 128, False)
        self.down4 = Conv(128, 128, 3, 2)
        self.out5 = C3k2(384, 256, True)

    def forward(self, x: torch.Tensor) -> list[torch.Tensor]:
        c3 = self.p3(self.stem(x))
        c4 = self.p4(c3)
        c5 = self.p5(c4)
        t4 = self.top4(torch.cat([self.up(c5), c4], 1))
        o3 = self.top3(torch.cat([self.up(t4), c3], 1))
        o4 = self.out4(torch.cat([self.down3(o3), t4], 1))
        o5 = self.out5(torch.cat([self.down4(o4), c5], 1))
        return [o3, o4, o5]


class Yolo11SegCost(nn.Module):
    """Backbone, FPN/PAN neck and segmentation head of YOLO11n-seg's layer recipe (module
    doc); input (B, 3, H, W) with H, W multiples of 32."""

    def __init__(self) -> None:
        super().__init__()
        self.trunk = Yolo11Trunk()
        self.head = SegmentHead((64, 128, 256))

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, ...]:
        return self.head(self.trunk(x))


def parameter_count(module: nn.Module) -> int:
    """Number of parameters (weights and biases)."""
    return sum(p.numel() for p in module.parameters())
