"""The scenario schema (pydantic v2): what a scenario YAML may say, with units resolved.

YAML keys carry no units (``bandwidth: 24 MHz``); the Python attributes do
(``bandwidth_hz``). Unknown keys are rejected; cross-field rules are checked here so the
engine only ever sees checked input.
"""

from __future__ import annotations

import difflib
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from gocfdr_des.channel.pathloss import check_model_name, path_loss_db
from gocfdr_des.scenario.quantities import (
    DurationS,
    FrequencyHz,
    LengthM,
    PowerDbm,
    PsdDbmPerHz,
    RatioDb,
)
from gocfdr_des.stages import SCHEME_IDS, STAGE_LABELS, SchemeId, required_stages


class StrictModel(BaseModel):
    """Frozen, no unknown keys, fields addressable by their YAML alias or Python name."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class FadingConfig(StrictModel):
    """Nakagami-m small-scale fading of the power gain (paper Sec. III-D, Table I)."""

    model: Literal["nakagami"] = "nakagami"
    m: float = Field(1.0, ge=0.5, description="shape parameter (1 = Rayleigh)")
    omega: float = Field(1.0, gt=0, description="scale parameter Omega = E[g]")


class LinkConfig(StrictModel):
    """One radio direction (Sec. III-D)."""

    carrier_hz: FrequencyHz = Field(alias="carrier", gt=0)
    distance_m: LengthM = Field(alias="distance", gt=0)
    tx_power_dbm: PowerDbm = Field(alias="tx_power")
    noise_psd_dbm_per_hz: PsdDbmPerHz = Field(-174.0, alias="noise_psd")
    noise_figure_db: RatioDb = Field(0.0, alias="noise_figure", ge=0)
    bandwidth_hz: FrequencyHz = Field(alias="bandwidth", gt=0)
    path_loss: str = Field("inf_dl", description="path-loss model name, see `gocfdr link --help`")
    check_validity: bool = Field(
        True, description="reject distances/carriers outside the model's stated validity range"
    )
    fading: FadingConfig = FadingConfig()

    @field_validator("path_loss")
    @classmethod
    def _known_model(cls, value: str) -> str:
        return check_model_name(value)

    @model_validator(mode="after")
    def _within_validity(self) -> LinkConfig:
        path_loss_db(
            self.path_loss, self.distance_m, self.carrier_hz, check_validity=self.check_validity
        )
        return self


class ChannelConfig(StrictModel):
    uplink: LinkConfig
    downlink: LinkConfig | None = None


class CameraConfig(StrictModel):
    """RGB-D camera of the UE (Sec. III-A, Table I)."""

    width_px: int = Field(alias="width", gt=0)
    height_px: int = Field(alias="height", gt=0)
    fps_hz: FrequencyHz = Field(alias="fps", gt=0)
    rgb_bytes_per_px: int = Field(3, alias="rgb_bytes_per_pixel", ge=0)
    depth_bytes_per_px: int = Field(2, alias="depth_bytes_per_pixel", ge=0)
    first_capture_s: DurationS = Field(0.0, alias="first_capture", ge=0)


class DeviceConfig(StrictModel):
    """A compute device: profiled per-stage costs, from a profile file and/or inline."""

    profile: str | None = Field(None, description="profile file, relative to the scenario file")
    name: str = "device"
    description: str = ""
    source: str = ""
    servers: int = Field(1, ge=1, description="parallel jobs (e.g. GPUs) the device can run")
    stages_s: dict[str, DurationS] = Field(default_factory=dict, alias="stages")

    @field_validator("stages_s")
    @classmethod
    def _known_stages(cls, stages: dict[str, float]) -> dict[str, float]:
        for stage, cost_s in stages.items():
            if stage not in STAGE_LABELS:
                hint = difflib.get_close_matches(stage, list(STAGE_LABELS), n=1)
                tip = f"; did you mean '{hint[0]}'?" if hint else ""
                raise ValueError(f"unknown stage {stage!r} (known: {', '.join(STAGE_LABELS)}){tip}")
            if not cost_s >= 0:
                raise ValueError(f"stage {stage!r} cost {cost_s!r} s must be >= 0")
        return stages


class HardwareConfig(StrictModel):
    ue: DeviceConfig
    edge: DeviceConfig


class SceneGraphRepr(StrictModel):
    """3D-SG: the byte length of the serialized triplet text of an example scene (Sec. III-C)."""

    example_triplets: list[tuple[str, str, str]] = Field(min_length=1)
    encoding: Literal["utf-8", "ascii", "utf-16"] = "utf-8"


class EdgePointsRepr(StrictModel):
    """Object edge points: points per object x objects x bytes per point (Sec. IV-B)."""

    points_per_object: int = Field(512, gt=0)
    objects: int = Field(gt=0)
    bytes_per_point: int = Field(gt=0)


class PointCloudRepr(StrictModel):
    """Full scene point cloud: an explicit point count, or the camera grid over a decimation."""

    points: int | None = Field(None, gt=0)
    decimation: int | None = Field(None, ge=1, description="keep every n-th pixel per axis")
    bytes_per_point: int = Field(gt=0)

    @model_validator(mode="after")
    def _one_size(self) -> PointCloudRepr:
        if (self.points is None) == (self.decimation is None):
            raise ValueError("give exactly one of 'points' or 'decimation'")
        return self


class RepresentationsConfig(StrictModel):
    scene_graph: SceneGraphRepr
    edge_points: EdgePointsRepr
    point_cloud: PointCloudRepr | None = None
    edge_input: Literal["rgbd", "point_cloud"] = Field(
        "rgbd", description="what the edge scheme uplinks: raw RGB-D frames or the point cloud"
    )

    @model_validator(mode="after")
    def _edge_input_defined(self) -> RepresentationsConfig:
        if self.edge_input == "point_cloud" and self.point_cloud is None:
            raise ValueError("edge_input is 'point_cloud' but no point_cloud block is given")
        return self


class SimulationConfig(StrictModel):
    """How the DES runs one point (Sec. IV-C timing; frame policy is this tool's)."""

    fault_time_s: DurationS = Field(0.0, alias="fault_time", ge=0)
    frame_policy: Literal["skip", "latest", "queue"] = Field(
        "skip",
        description="captures while the pipeline is full: skip them, keep only the latest, "
        "or hold up to queue_capacity in FIFO order",
    )
    queue_capacity: int = Field(4, ge=1)
    max_in_flight: int = Field(1, ge=1, description="frames in the pipeline at once")
    horizon_s: DurationS = Field(600.0, alias="horizon", gt=0)


class ThresholdsConfig(StrictModel):
    """B1/B2 root finding (Sec. IV-C) over a bracketing bandwidth range."""

    enabled: bool = True
    search_min_hz: FrequencyHz = Field(1e3, alias="search_min", gt=0)
    search_max_hz: FrequencyHz = Field(1e12, alias="search_max", gt=0)

    @model_validator(mode="after")
    def _ordered(self) -> ThresholdsConfig:
        if not self.search_min_hz < self.search_max_hz:
            raise ValueError(
                f"search_min {self.search_min_hz:g} Hz must be below search_max "
                f"{self.search_max_hz:g} Hz"
            )
        return self


class ReportConfig(StrictModel):
    curve_min_hz: FrequencyHz | None = Field(None, alias="curve_min", gt=0)
    curve_max_hz: FrequencyHz | None = Field(None, alias="curve_max", gt=0)
    curve_points: int = Field(241, ge=2)
    reference: str | None = Field(None, description="paper values to compare against (YAML)")


class SweepConfig(StrictModel):
    """Sweep over dotted YAML keys: ``grid`` (cartesian product) and/or ``zip`` (lock-step)."""

    grid: dict[str, Any] = Field(default_factory=dict)
    zip: dict[str, Any] = Field(default_factory=dict)


class ScenarioSpec(StrictModel):
    """A whole scenario, validated."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    seed: int = Field(0, ge=0)
    channel: ChannelConfig
    camera: CameraConfig
    hardware: HardwareConfig
    representations: RepresentationsConfig
    schemes: list[SchemeId] = Field(default_factory=lambda: list(SCHEME_IDS), min_length=1)
    simulation: SimulationConfig = SimulationConfig()
    thresholds: ThresholdsConfig = ThresholdsConfig()
    report: ReportConfig = ReportConfig()
    sweep: SweepConfig = SweepConfig()

    @field_validator("schemes")
    @classmethod
    def _unique(cls, schemes: list[str]) -> list[str]:
        if len(set(schemes)) != len(schemes):
            raise ValueError(f"schemes {schemes} lists a scheme twice")
        return schemes

    @model_validator(mode="after")
    def _profiles_cover_schemes(self) -> ScenarioSpec:
        for scheme in self.schemes:
            for location in ("ue", "edge"):
                device: DeviceConfig = getattr(self.hardware, location)
                missing = [s for s in required_stages(scheme, location) if s not in device.stages_s]
                if missing:
                    raise ValueError(
                        f"scheme {scheme!r} needs stage(s) {missing} on hardware.{location} "
                        f"('{device.name}'), whose profile has {sorted(device.stages_s)}"
                    )
        return self
