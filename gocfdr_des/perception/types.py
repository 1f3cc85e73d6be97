"""Data types shared by the perception stages (the perception contract).

Conventions: the camera frame is OpenCV's (x right, y down, z forward), in metres;
``cam_to_world`` maps homogeneous camera-frame points to the world frame. Node names are
MuJoCo body names of objects and fixtures, robot names (all links of one arm and gripper
are one node) and ``human`` (body and hand one node). Every type validates the shapes and
dtypes of its arrays on construction and raises ``ValueError`` naming the field.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["CameraIntrinsics", "Contour", "InstanceMasks", "ObjectCloud", "RgbdFrame"]

_MM_PER_M = 1000.0
_UINT16_MAX = 65535


def _check_array(
    owner: str,
    field: str,
    value: object,
    dtype: type[np.generic],
    shape: tuple[int | None, ...],
) -> np.ndarray:
    """Return ``value`` if it is an ndarray of ``dtype`` matching ``shape`` (None = any)."""
    if not isinstance(value, np.ndarray):
        raise ValueError(f"{owner}.{field} must be a numpy array, got {type(value).__name__}")
    if value.dtype != np.dtype(dtype):
        raise ValueError(
            f"{owner}.{field} must have dtype {np.dtype(dtype).name}, got {value.dtype.name}"
        )
    ok = value.ndim == len(shape) and all(
        want is None or got == want for got, want in zip(value.shape, shape, strict=True)
    )
    if not ok:
        wanted = "(" + ", ".join("*" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"{owner}.{field} must have shape {wanted}, got {value.shape}")
    return value


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of an ideal (distortion-free) camera, in pixels.

    A camera-frame point ``(x, y, z)`` (OpenCV frame, ``z > 0``) projects to the pixel
    ``u = fx x / z + cx``, ``v = fy y / z + cy`` (Hartley & Zisserman, eq. 6.5), with pixel
    centres at integer coordinates and ``(0, 0)`` the centre of the top-left pixel.
    """

    width_px: int
    height_px: int
    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float

    def __post_init__(self) -> None:
        for name in ("width_px", "height_px"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(
                    f"CameraIntrinsics.{name} must be a positive integer, got {value!r}"
                )
        for name in ("fx_px", "fy_px"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value)):
                raise ValueError(f"CameraIntrinsics.{name} must be a finite number, got {value!r}")
            if value <= 0:
                raise ValueError(f"CameraIntrinsics.{name} must be > 0, got {value!r}")
        for name in ("cx_px", "cy_px"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value)):
                raise ValueError(f"CameraIntrinsics.{name} must be a finite number, got {value!r}")

    @classmethod
    def from_fovy(cls, width_px: int, height_px: int, fovy_deg: float) -> CameraIntrinsics:
        """Square-pixel intrinsics of a camera with vertical field of view ``fovy_deg``.

        ``fy = (H / 2) / tan(fovy / 2)``, ``fx = fy`` (square pixels, as MuJoCo renders) and the
        principal point at the image centre ``((W - 1) / 2, (H - 1) / 2)``.
        """
        if not (isinstance(fovy_deg, (int, float)) and 0.0 < fovy_deg < 180.0):
            raise ValueError(f"fovy_deg must be in (0, 180) degrees, got {fovy_deg!r}")
        f_px = (height_px / 2.0) / math.tan(math.radians(fovy_deg) / 2.0)
        return cls(
            width_px=int(width_px),
            height_px=int(height_px),
            fx_px=float(f_px),
            fy_px=float(f_px),
            cx_px=(width_px - 1) / 2.0,
            cy_px=(height_px - 1) / 2.0,
        )

    @property
    def fovy_deg(self) -> float:
        """Vertical field of view in degrees, ``2 atan((H / 2) / fy)``."""
        return math.degrees(2.0 * math.atan((self.height_px / 2.0) / self.fy_px))

    @property
    def matrix(self) -> np.ndarray:
        """The 3x3 calibration matrix ``K`` (float64)."""
        return np.array(
            [
                [self.fx_px, 0.0, self.cx_px],
                [0.0, self.fy_px, self.cy_px],
                [0.0, 0.0, 1.0],
            ],
            dtype=np.float64,
        )


@dataclass(frozen=True)
class RgbdFrame:
    """One rendered RGB-D frame with its instance segmentation and pose.

    ``depth_m`` is the z-depth along the optical axis in the OpenCV camera frame (not the
    ray length), 0.0 where the sensor has no return. ``instance_ids`` holds 0 for background
    and ``k`` for the node ``nodes[k - 1]``.
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    instance_ids: np.ndarray
    nodes: tuple[str, ...]
    intrinsics: CameraIntrinsics
    cam_to_world: np.ndarray

    def __post_init__(self) -> None:
        if not isinstance(self.intrinsics, CameraIntrinsics):
            raise ValueError("RgbdFrame.intrinsics must be a CameraIntrinsics")
        h, w = self.intrinsics.height_px, self.intrinsics.width_px
        _check_array("RgbdFrame", "rgb", self.rgb, np.uint8, (h, w, 3))
        _check_array("RgbdFrame", "depth_m", self.depth_m, np.float32, (h, w))
        _check_array("RgbdFrame", "instance_ids", self.instance_ids, np.int32, (h, w))
        _check_array("RgbdFrame", "cam_to_world", self.cam_to_world, np.float64, (4, 4))
        if not isinstance(self.nodes, tuple) or not all(isinstance(n, str) for n in self.nodes):
            raise ValueError("RgbdFrame.nodes must be a tuple of str")
        if self.instance_ids.size:
            lo, hi = int(self.instance_ids.min()), int(self.instance_ids.max())
            if lo < 0 or hi > len(self.nodes):
                raise ValueError(
                    f"RgbdFrame.instance_ids must lie in [0, {len(self.nodes)}] "
                    f"(len(nodes)), got [{lo}, {hi}]"
                )
        if not np.all(np.isfinite(self.depth_m)) or float(self.depth_m.min(initial=0.0)) < 0.0:
            raise ValueError("RgbdFrame.depth_m must be finite and >= 0 (0 = no return)")

    def depth_mm(self) -> np.ndarray:
        """Depth as sent: uint16 millimetres, rounded to the nearest mm, 0 = no return.

        Depths beyond 65.535 m (the uint16 range) are sent as 0 (no return).
        """
        mm = np.rint(self.depth_m.astype(np.float64) * _MM_PER_M)
        mm[(mm > _UINT16_MAX) | (mm < 0)] = 0
        return mm.astype(np.uint16)


@dataclass(frozen=True)
class InstanceMasks:
    """Output of segmentation: an instance-id image with a label and score per instance."""

    ids: np.ndarray
    labels: tuple[str, ...]
    scores: np.ndarray

    def __post_init__(self) -> None:
        _check_array("InstanceMasks", "ids", self.ids, np.int32, (None, None))
        if not isinstance(self.labels, tuple) or not all(isinstance(n, str) for n in self.labels):
            raise ValueError("InstanceMasks.labels must be a tuple of str")
        _check_array("InstanceMasks", "scores", self.scores, np.float32, (len(self.labels),))
        if self.ids.size:
            lo, hi = int(self.ids.min()), int(self.ids.max())
            if lo < 0 or hi > len(self.labels):
                raise ValueError(
                    f"InstanceMasks.ids must lie in [0, {len(self.labels)}] (len(labels)), "
                    f"got [{lo}, {hi}]"
                )

    @classmethod
    def of_renderer(cls, instance_ids: np.ndarray, nodes: Sequence[str]) -> InstanceMasks:
        """The renderer's true instance masks (score 1 for every node)."""
        return cls(instance_ids, tuple(nodes), np.ones(len(nodes), dtype=np.float32))


@dataclass(frozen=True)
class ObjectCloud:
    """Output of back-projection: one object's points in the world frame with colours."""

    label: str
    points_m: np.ndarray
    colors: np.ndarray

    def __post_init__(self) -> None:
        if not isinstance(self.label, str):
            raise ValueError("ObjectCloud.label must be a str")
        _check_array("ObjectCloud", "points_m", self.points_m, np.float32, (None, 3))
        _check_array("ObjectCloud", "colors", self.colors, np.uint8, (self.points_m.shape[0], 3))


@dataclass(frozen=True)
class Contour:
    """Output of the B-spline fit: a closed top-view outline (world x-y) with its z range."""

    label: str
    outline_xy_m: np.ndarray
    z_min_m: float
    z_max_m: float

    def __post_init__(self) -> None:
        if not isinstance(self.label, str):
            raise ValueError("Contour.label must be a str")
        _check_array("Contour", "outline_xy_m", self.outline_xy_m, np.float64, (None, 2))
        for name in ("z_min_m", "z_max_m"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value)):
                raise ValueError(f"Contour.{name} must be a finite number, got {value!r}")
        if self.z_min_m > self.z_max_m:
            raise ValueError(
                f"Contour.z_min_m ({self.z_min_m}) must not exceed z_max_m ({self.z_max_m})"
            )
