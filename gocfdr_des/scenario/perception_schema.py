"""The ``cosim.camera:`` block: the calibrated RGB-D camera of the factory cells.

An ideal pinhole camera with square pixels and the principal point at the image centre
(MuJoCo renders exactly this model), given by its resolution and vertical field of view, plus
the depth-noise model of :mod:`gocfdr_des.perception.depth_noise`. The defaults describe a
RealSense-D435-like depth camera at VGA: 640 x 480 px and a 58 degree vertical field of view
(Intel RealSense D400 series datasheet, rev. 0.9: depth FOV 87 x 58 degrees).
"""

from __future__ import annotations

from pydantic import Field, model_validator

from gocfdr_des.scenario.base import StrictModel

__all__ = [
    "DEFAULT_FOVY_DEG",
    "MAX_HEIGHT_PX",
    "MAX_WIDTH_PX",
    "DepthNoiseConfig",
    "RgbdCameraConfig",
]

MAX_WIDTH_PX = 1920
"""Largest image width (the scenes' offscreen buffer, ``<global offwidth>``)."""
MAX_HEIGHT_PX = 1080
"""Largest image height (the scenes' offscreen buffer, ``<global offheight>``)."""
DEFAULT_FOVY_DEG = 42.0
"""Vertical field of view of the RealSense D400 depth imager (datasheet: 87 x 58 deg)."""


class DepthNoiseConfig(StrictModel):
    """Axial depth noise ``sigma(z) = a + b (z - z0)^2``, range limits and quantisation.

    Defaults: the structured-light model fitted by Nguyen, Izadi and Lovell, "Modeling Kinect
    Sensor Noise for Improved 3D Reconstruction and Tracking", 3DIMPVT 2012, eq. (6):
    ``sigma_z = 0.0012 + 0.0019 (z - 0.4)^2`` m, valid over the 0.4-4 m operating range,
    beyond which the sensor returns nothing; depth is sent in whole millimetres.
    """

    sigma_base_m: float = Field(0.0012, alias="sigma_base", ge=0, description="a, metres")
    sigma_quad_per_m: float = Field(
        0.0019, alias="sigma_quad", ge=0, description="b, 1/metre (sigma grows as b z^2)"
    )
    offset_m: float = Field(0.4, alias="offset", ge=0, description="z0, metres")
    min_range_m: float = Field(0.4, alias="min_range", ge=0, description="nearer: no return")
    max_range_m: float = Field(4.0, alias="max_range", gt=0, description="farther: no return")
    quantum_m: float = Field(0.001, alias="quantum", gt=0, description="depth resolution")

    @model_validator(mode="after")
    def _ordered(self) -> DepthNoiseConfig:
        if not self.min_range_m < self.max_range_m:
            raise ValueError(
                f"min_range {self.min_range_m:g} m must be below max_range {self.max_range_m:g} m"
            )
        return self


class RgbdCameraConfig(StrictModel):
    """Resolution and vertical field of view of the RGB-D camera ``rgbd`` of each cell."""

    width_px: int = Field(
        640, alias="width", ge=16, le=MAX_WIDTH_PX, description="image width, pixels"
    )
    height_px: int = Field(
        480, alias="height", ge=16, le=MAX_HEIGHT_PX, description="image height, pixels"
    )
    fovy_deg: float = Field(
        DEFAULT_FOVY_DEG, alias="fovy", gt=1, lt=170, description="vertical field of view, deg"
    )
    depth_noise: DepthNoiseConfig = DepthNoiseConfig()
