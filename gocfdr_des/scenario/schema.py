"""The scenario schema (pydantic v2): what a scenario YAML may say, with units resolved.

YAML keys carry no units (``bandwidth: 24 MHz``); the Python attributes do
(``bandwidth_hz``). Unknown keys are rejected; cross-field rules are checked here so the
engine only ever sees checked input.
"""

from __future__ import annotations

import difflib
from typing import Any, Literal

from pydantic import (
    Field,
    field_validator,
    model_validator,
)

from gocfdr_des.channel.pathloss import check_model_name, model_names, path_loss_db
from gocfdr_des.scenario.base import (
    DESCRIPTION_MAX_CHARS,
    NAME_MAX_CHARS,
    FaultsConfig,
    StageCost,
    StrictModel,
    cost_mean_s,
)
from gocfdr_des.scenario.cosim_schema import CosimConfig
from gocfdr_des.scenario.fdr_schema import FdrConfig
from gocfdr_des.scenario.quantities import (
    DurationS,
    FrequencyHz,
    LengthM,
    PowerDbm,
    PsdDbmPerHz,
    RatioDb,
)
from gocfdr_des.scenario.report_schema import ReportConfig
from gocfdr_des.scenario.representations_schema import (
    RepresentationsConfig,
)
from gocfdr_des.scenario.sensitivity_schema import SensitivityConfig, check_inputs
from gocfdr_des.vocabulary import DEVICE_STAGES, SCHEME_IDS, SchemeId, required_stages


class FadingConfig(StrictModel):
    """Nakagami-m small-scale fading of the power gain (paper Sec. III-D, Table I).

    ``mode: mean`` is the paper's static analysis (the link runs at ``E[g]``); ``mode: block``
    draws an independent gain per coherence block of ``coherence_time``.
    """

    model: Literal["nakagami"] = "nakagami"
    m: float = Field(1.0, ge=0.5, le=1e4, description="shape parameter (1 = Rayleigh), 0.5 to 1e4")
    omega: float = Field(
        1.0, gt=0, le=1e6, description="scale parameter Omega = E[g], > 0 and at most 1e6 (60 dB)"
    )
    mode: Literal["mean", "block"] = "mean"
    coherence_time_s: DurationS = Field(
        0.01,
        alias="coherence_time",
        gt=0,
        description="block length of mode 'block'; horizon / coherence_time blocks per UE "
        "count against the work limit (see `gocfdr_des.scenario.limits`)",
    )


class StepsProfileConfig(StrictModel):
    times_s: list[DurationS] = Field(
        alias="times", min_length=1, description="required; step times, from 0 s, increasing"
    )
    values_hz: list[FrequencyHz] = Field(
        alias="values", min_length=1, description="required; bandwidth from each time on"
    )

    @model_validator(mode="after")
    def _shape(self) -> StepsProfileConfig:
        if len(self.times_s) != len(self.values_hz):
            raise ValueError("times and values need the same length")
        if self.times_s[0] != 0:
            raise ValueError(f"the first time must be 0 s, not {self.times_s[0]:g} s")
        if any(b <= a for a, b in zip(self.times_s, self.times_s[1:], strict=False)):
            raise ValueError("times must increase")
        if any(v <= 0 for v in self.values_hz):
            raise ValueError("values must be > 0 Hz")
        return self


class RandomWalkProfileConfig(StrictModel):
    """Geometric random walk of the available bandwidth, starting at the link's ``bandwidth``."""

    step_s: DurationS = Field(alias="step", gt=0)
    sigma_db: float = Field(gt=0, description="std of each step, dB")
    low_hz: FrequencyHz = Field(alias="low", gt=0)
    high_hz: FrequencyHz = Field(alias="high", gt=0)


class BandwidthProfileConfig(StrictModel):
    """Time-varying available bandwidth: explicit ``steps`` or a ``random_walk``."""

    steps: StepsProfileConfig | None = None
    random_walk: RandomWalkProfileConfig | None = None

    @model_validator(mode="after")
    def _one(self) -> BandwidthProfileConfig:
        if (self.steps is None) == (self.random_walk is None):
            raise ValueError("give exactly one of 'steps' or 'random_walk'")
        return self


class LinkConfig(StrictModel):
    """One radio direction (Sec. III-D)."""

    carrier_hz: FrequencyHz = Field(
        alias="carrier", gt=0, le=1e12, description="required; carrier frequency, at most 1 THz"
    )
    distance_m: LengthM = Field(alias="distance", gt=0, description="required; UE to edge AP")
    tx_power_dbm: PowerDbm = Field(
        alias="tx_power", ge=-100, le=100, description="required; -100 dBm to 100 dBm (10 MW)"
    )
    noise_psd_dbm_per_hz: PsdDbmPerHz = Field(
        -174.0, alias="noise_psd", ge=-250, le=0, description="-250 to 0 dBm/Hz (thermal: -174)"
    )
    noise_figure_db: RatioDb = Field(
        0.0, alias="noise_figure", ge=0, le=60, description="receiver noise figure, 0 to 60 dB"
    )
    bandwidth_hz: FrequencyHz = Field(
        alias="bandwidth", gt=0, le=1e12, description="required; > 0 and at most 1 THz"
    )
    path_loss: str = Field(
        "inf_dl", description=f"path-loss model, one of {', '.join(model_names())}"
    )
    check_validity: bool = Field(
        True, description="reject distances/carriers outside the model's stated validity range"
    )
    fading: FadingConfig = FadingConfig()
    shadowing: bool = Field(
        False, description="log-normal shadowing per placement with the model's sigma_SF"
    )
    rate_mode: Literal["adaptive", "fixed"] = Field(
        "adaptive", description="adaptive: Shannon rate per block; fixed: outage below target"
    )
    target_spectral_efficiency: float | None = Field(
        None, gt=0, description="fixed-rate target, bit/s/Hz"
    )
    access: Literal["ofdma", "tdma"] = Field(
        "ofdma", description="how concurrent transfers share the band"
    )
    bandwidth_profile: BandwidthProfileConfig | None = None

    @field_validator("path_loss")
    @classmethod
    def _known_model(cls, value: str) -> str:
        return check_model_name(value)

    @model_validator(mode="after")
    def _within_validity(self) -> LinkConfig:
        path_loss_db(
            self.path_loss, self.distance_m, self.carrier_hz, check_validity=self.check_validity
        )
        if self.rate_mode == "fixed" and self.target_spectral_efficiency is None:
            raise ValueError("rate_mode 'fixed' needs target_spectral_efficiency (bit/s/Hz)")
        return self


class ChannelConfig(StrictModel):
    uplink: LinkConfig = Field(description="required; UE to edge (carries the sensing payload)")
    downlink: LinkConfig | None = Field(None, description="edge to UE (default: none)")


class CameraConfig(StrictModel):
    """RGB-D camera of the UE (Sec. III-A, Table I)."""

    width_px: int = Field(alias="width", gt=0, description="required; image width, pixels")
    height_px: int = Field(alias="height", gt=0, description="required; image height, pixels")
    fps_hz: FrequencyHz = Field(
        alias="fps",
        gt=0,
        description="required; capture rate. With the defaults (fault_time 0, random_phase "
        "false) the fault meets the first capture, so the rate barely matters; "
        "fps x simulated time x UEs counts against the work limit",
    )
    rgb_bytes_per_px: int = Field(3, alias="rgb_bytes_per_pixel", ge=0)
    depth_bytes_per_px: int = Field(2, alias="depth_bytes_per_pixel", ge=0)
    first_capture_s: DurationS = Field(0.0, alias="first_capture", ge=0)
    random_phase: bool = Field(
        False, description="draw each UE's first capture uniformly in one frame period"
    )
    jitter_s: DurationS = Field(
        0.0,
        alias="jitter",
        ge=0,
        description="scale sigma of a capture's half-normal delay |N(0, sigma)| after its tick "
        "(its RMS; a capture is never early, and delays do not accumulate)",
    )
    trigger: Literal["periodic", "fault"] = Field(
        "periodic",
        description="periodic frames, or one frame at each fault (ideal event-triggered camera)",
    )


class DeviceConfig(StrictModel):
    """A compute device: profiled per-stage costs, from a profile file and/or inline."""

    profile: str | None = Field(None, description="profile file, relative to the scenario file")
    name: str = "device"
    description: str = ""
    source: str = ""
    servers: int = Field(1, ge=1, description="parallel jobs (e.g. GPUs) the device can run")
    stages_s: dict[str, StageCost] = Field(default_factory=dict, alias="stages")

    @field_validator("stages_s")
    @classmethod
    def _known_stages(cls, stages: dict[str, object]) -> dict[str, object]:
        for stage, cost in stages.items():
            cost_s = cost_mean_s(cost)
            if stage not in DEVICE_STAGES:
                hint = difflib.get_close_matches(stage, list(DEVICE_STAGES), n=1)
                tip = f"; did you mean '{hint[0]}'?" if hint else ""
                raise ValueError(
                    f"unknown stage {stage!r} (known: {', '.join(DEVICE_STAGES)}){tip}"
                )
            if not cost_s >= 0:
                raise ValueError(f"stage {stage!r} cost {cost_s!r} s must be >= 0")
        return stages


class HardwareConfig(StrictModel):
    ue: DeviceConfig = Field(description="required; the UE's device (profile file and/or stages)")
    edge: DeviceConfig = Field(description="required; the edge server's device")


class SimulationConfig(StrictModel):
    """How the DES runs one point (Sec. IV-C timing; frame policy is this tool's)."""

    fault_time_s: DurationS = Field(0.0, alias="fault_time", ge=0)
    fault_spread_s: DurationS = Field(
        0.0,
        alias="fault_spread",
        ge=0,
        description="the single fault falls uniformly in [fault_time, fault_time + spread]",
    )
    frame_policy: Literal["skip", "latest", "queue"] = Field(
        "skip",
        description="captures while the pipeline is full: skip them, keep only the latest, "
        "or hold up to queue_capacity in FIFO order",
    )
    queue_capacity: int = Field(4, ge=1)
    max_in_flight: int = Field(1, ge=1, description="frames in the pipeline at once")
    horizon_s: DurationS = Field(
        600.0,
        alias="horizon",
        gt=0,
        description="simulated time after the last fault; each scheme's analytic detection "
        "latency must fit in it",
    )


class PlacementConfig(StrictModel):
    """UEs placed uniformly at random in a rectangular hall, the edge AP at ``edge_at``."""

    hall_m: tuple[LengthM, LengthM] = Field(
        alias="hall", description="required; [width, depth] of the hall, e.g. [40 m, 20 m]"
    )
    edge_at_m: tuple[LengthM, LengthM] | None = Field(None, alias="edge_at")
    height_difference_m: LengthM = Field(0.0, alias="height_difference", ge=0)
    min_distance_m: LengthM = Field(1.0, alias="min_distance", gt=0)


class CellConfig(StrictModel):
    """A factory cell: N UEs sharing the uplink and the edge server ."""

    ues: int = Field(1, ge=1, description="UEs in the cell; at most 10,000 unless --no-limits")
    distances_m: list[LengthM] | None = Field(None, alias="distances")
    placement: PlacementConfig | None = None
    faults: FaultsConfig = FaultsConfig()
    edge_queue: Literal["fifo", "priority"] = Field(
        "fifo", description="edge GPU queue: FIFO, or motion-level faults first"
    )
    duration_s: DurationS = Field(
        60.0, alias="duration", gt=0, description="fault arrivals are generated over this time"
    )

    @model_validator(mode="after")
    def _placement(self) -> CellConfig:
        if self.distances_m is not None and self.placement is not None:
            raise ValueError("give distances or placement, not both")
        if self.distances_m is not None and len(self.distances_m) != self.ues:
            raise ValueError(f"{len(self.distances_m)} distances for {self.ues} UEs")
        if self.distances_m is not None and any(d <= 0 for d in self.distances_m):
            raise ValueError("distances must be > 0 m")
        return self


class ReplicationsConfig(StrictModel):
    """Independent replications: a fixed count, or until the mean is precise enough."""

    count: int = Field(
        1, ge=1, description="replications per point; at most 1,000,000 unless --no-limits"
    )
    target_rel_half_width: float | None = Field(None, gt=0, description="of the 95 % CI")
    target_abs_half_width_s: DurationS | None = Field(None, alias="target_abs_half_width", gt=0)
    min_count: int = Field(10, ge=2)
    max_count: int = Field(1000, ge=2)
    batch: int = Field(10, ge=1)

    @property
    def precision_driven(self) -> bool:
        return self.target_rel_half_width is not None or self.target_abs_half_width_s is not None


class StatisticsConfig(StrictModel):
    """The summary statistics: the latency deadline, the quantiles and the confidence level
    of every interval."""

    deadline_s: DurationS = Field(0.2, alias="deadline", gt=0)
    quantiles: list[float] = Field(
        default_factory=lambda: [0.05, 0.5, 0.9, 0.95, 0.99],
        min_length=1,
        max_length=99,
        description="latency quantiles reported, each in (0, 1); 1 to 99 of them",
    )
    confidence: float = Field(0.95, gt=0, lt=1)

    @field_validator("quantiles")
    @classmethod
    def _in_unit_interval(cls, values: list[float]) -> list[float]:
        if any(not 0 < q < 1 for q in values):
            raise ValueError(f"quantiles {values} must lie in (0, 1)")
        return values


class OnlineConfig(StrictModel):
    """Online Algorithm 1: the scheme for one fault level is re-chosen every decision window
    from the bandwidth estimated from recent transfers, against an oracle that knows it."""

    fault_level: Literal["task", "motion"] = "motion"
    window_s: DurationS = Field(1.0, alias="window", gt=0)
    ewma_alpha: float = Field(0.3, gt=0, le=1, description="weight of the newest measurement")
    probe_bytes: int = Field(1500, ge=1, description="status message sent every window")
    initial: Literal["local", "edge"] = "local"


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


class SweepConfig(StrictModel):
    """Sweep over dotted YAML keys: ``grid`` (cartesian product) and/or ``zip`` (lock-step)."""

    grid: dict[str, Any] = Field(
        default_factory=dict,
        description="dotted key -> list of values, or {linspace|logspace: {start, stop, num}} "
        "with start and stop as values with units (not exponents); cartesian product. At most "
        "10,000 points in the whole sweep unless --no-limits",
    )
    zip: dict[str, Any] = Field(
        default_factory=dict,
        description="dotted key -> values as in grid, advanced in lock-step (equal lengths)",
    )


class ScenarioSpec(StrictModel):
    """A whole scenario, validated."""

    name: str = Field(
        pattern=r"^[A-Za-z0-9_.-]+$",
        max_length=NAME_MAX_CHARS,
        description=f"required; letters, digits, '_', '.', '-', at most {NAME_MAX_CHARS}",
    )
    description: str = Field(
        "", max_length=DESCRIPTION_MAX_CHARS, description="free text, copied into the report"
    )
    seed: int = Field(0, ge=0, description="root of every random stream (SeedSequence)")
    channel: ChannelConfig = Field(description="required; the radio links (Sec. III-D)")
    camera: CameraConfig = Field(description="required; the UE's RGB-D camera")
    hardware: HardwareConfig = Field(description="required; UE and edge compute devices")
    representations: RepresentationsConfig = Field(
        description="required; sizes of the uplinked representations"
    )
    schemes: list[SchemeId] = Field(
        default_factory=lambda: list(SCHEME_IDS),
        min_length=1,
        description="detection schemes to simulate (default: local_task, local_motion, edge)",
    )
    simulation: SimulationConfig = SimulationConfig()
    cell: CellConfig = CellConfig()
    replications: ReplicationsConfig = ReplicationsConfig()
    statistics: StatisticsConfig = StatisticsConfig()
    thresholds: ThresholdsConfig = ThresholdsConfig()
    online: OnlineConfig | None = None
    report: ReportConfig = ReportConfig()
    sweep: SweepConfig = SweepConfig()
    fdr: FdrConfig | None = None
    cosim: CosimConfig | None = None
    sensitivity: SensitivityConfig | None = Field(
        None, description="uncertain inputs and outputs of a sensitivity analysis"
    )

    @model_validator(mode="after")
    def _cosim_needs_fdr(self) -> ScenarioSpec:
        if self.cosim is not None and self.fdr is None:
            raise ValueError("a 'cosim' section needs an 'fdr' section (framework, task)")
        return self

    @model_validator(mode="after")
    def _factory_tasks_known(self) -> ScenarioSpec:
        """Every task of ``cosim.factory.tasks`` has its ``fdr.tasks`` entry (its recovery
        motions), checked at load rather than in a worker mid-run."""
        factory = self.cosim.factory if self.cosim is not None else None
        if factory is not None and self.fdr is not None:
            missing = [t for t in factory.tasks if t not in self.fdr.tasks]
            if missing:
                raise ValueError(
                    f"cosim.factory.tasks {missing} have no entry in fdr.tasks (known: "
                    f"{', '.join(sorted(self.fdr.tasks))})"
                )
        return self

    @model_validator(mode="after")
    def _sensitivity_inputs(self) -> ScenarioSpec:
        if self.sensitivity is not None:
            if self.cosim is not None:
                raise ValueError(
                    "sensitivity: analyses run on fdr and latency scenarios, not cosim"
                )
            check_inputs(self.sensitivity, self.model_dump(by_alias=True, mode="json"))
        return self

    @field_validator("schemes")
    @classmethod
    def _unique(cls, schemes: list[str]) -> list[str]:
        if len(set(schemes)) != len(schemes):
            raise ValueError(f"schemes {schemes} lists a scheme twice")
        return schemes

    @model_validator(mode="after")
    def _measured_at_camera_resolution(self) -> ScenarioSpec:
        measured = self.representations.measured
        camera = (self.camera.width_px, self.camera.height_px)
        if measured is not None and tuple(measured.resolution) != camera:
            raise ValueError(
                f"representations.from_profile: payloads measured at "
                f"{measured.resolution[0]}x{measured.resolution[1]} "
                f"({measured.source or 'measured'}), but the camera is "
                f"{camera[0]}x{camera[1]}; profile at the camera's resolution "
                "(gocfdr profile --resolution WxH)"
            )
        return self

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
