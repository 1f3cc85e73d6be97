"""The ``fdr:`` section of a scenario: frameworks, tasks, faults, language-model serving.

FDR time (paper Sec. III-E) runs from the fault to the end of the recovery motion. The
section chooses one framework, one task and one fault type (sweep them with
``sweep.grid.fdr.framework`` etc.), the edge serving set-up and each framework's settings.
Every probability and cost here is a stated model input, not a measured result, except
where ``detection.from_accuracy`` names the scene-graph network's measured accuracy: then
GoC's per-frame detection probability is derived from it
(:mod:`gocfdr_des.scenario.detection_schema`).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import (
    Field,
    SerializerFunctionWrapHandler,
    field_validator,
    model_serializer,
    model_validator,
)

from gocfdr_des.scenario.base import (
    FaultsConfig,
    StageCost,
    StageCostConfig,
    StrictModel,
    cost_mean_s,
)
from gocfdr_des.scenario.detection_schema import (
    DetectionConfig,
    MeasuredDetection,
    measured_detection,
    omit_unset,
)
from gocfdr_des.scenario.model_validity import model_validity
from gocfdr_des.scenario.motions import MotionEntry, read_motion_index
from gocfdr_des.scenario.quantities import DurationS, FrequencyHz, LengthM
from gocfdr_des.vocabulary import (
    FAULT_LEVEL,
    FAULT_TYPES,
    FaultType,
    FrameworkId,
    framework_named,
)


class Probability(StrictModel):
    """A probability per fault level, optionally refined per fault type."""

    task: float = Field(1.0, ge=0, le=1)
    motion: float = Field(1.0, ge=0, le=1)
    object_drop: float | None = Field(None, ge=0, le=1)
    placement_noise: float | None = Field(None, ge=0, le=1)
    external_disturbance: float | None = Field(None, ge=0, le=1)

    def of(self, level: str, fault: str | None = None) -> float:
        """The fault type's value where given, else its level's."""
        specific = getattr(self, fault) if fault in FAULT_TYPES else None
        if specific is not None:
            return specific
        return self.task if level == "task" else self.motion


class MeasuredInference(StrictModel):
    """A measured profile that replaces the cost model for one model: TTFT and TPOT, or the
    whole request latency as a distribution."""

    ttft_s: DurationS | None = Field(None, alias="ttft", ge=0)
    tpot_s: DurationS | None = Field(None, alias="tpot", ge=0)
    latency: StageCost | None = None
    source: str = ""

    @model_validator(mode="after")
    def _one_form(self) -> MeasuredInference:
        timed = self.ttft_s is not None and self.tpot_s is not None
        if timed == (self.latency is not None):
            raise ValueError("give either ttft and tpot, or latency")
        return self


class EfficiencyConfig(StrictModel):
    compute: float = Field(gt=0, le=1, description="achieved / peak FLOP/s in prefill (MFU)")
    bandwidth: float = Field(gt=0, le=1, description="achieved / peak bytes/s in decode (MBU)")
    ttft_overhead_s: DurationS = Field(
        0.0, alias="ttft_overhead", ge=0, description="fixed serving cost before the first token"
    )
    decode_overhead_s: DurationS = Field(
        0.0, alias="decode_overhead", ge=0, description="fixed serving cost of each decode step"
    )


class ScaleFactors(StrictModel):
    compute: float = Field(1.0, gt=0, description="multiplies MFU (clipped to 1)")
    bandwidth: float = Field(1.0, gt=0, description="multiplies MBU (clipped to 1)")
    ttft_overhead: float = Field(1.0, ge=0, description="multiplies the TTFT overhead")
    decode_overhead: float = Field(1.0, ge=0, description="multiplies the per-step overhead")


class EfficiencyScale(StrictModel):
    """Factors on the efficiencies per model family (calibration uncertainty, for
    sensitivity analyses; 1 = as calibrated or given)."""

    text: ScaleFactors = ScaleFactors()
    vision: ScaleFactors = ScaleFactors()


class BatchingConfig(StrictModel):
    """How the edge serves concurrent requests of one model (:mod:`gocfdr_des.compute.batching`)."""

    mode: Literal["exclusive", "continuous"] = Field(
        "exclusive",
        description="exclusive: one request at a time holds its tensor-parallel group; "
        "continuous: the model's requests share engine steps (vLLM-like continuous batching)",
    )
    token_budget: int = Field(8192, ge=1, description="tokens per engine step")
    max_running: int = Field(256, ge=1, description="requests decoding at once")
    chunked_prefill: bool = Field(True, description="prompt chunks ride along the decodes")
    replicas: int | None = Field(
        None,
        ge=1,
        description="engines per model, each on its own tensor-parallel group with its own "
        "weights (none: as many groups as the edge GPUs hold, gpus // tp)",
    )
    per_request: float | Literal["fitted"] = Field(
        "fitted",
        description="step cost per extra request in the batch, s; 'fitted': the stack's fit "
        "to compute/data/batching_measurements.yaml (vllm unless fdr.serving.stack says)",
    )

    @field_validator("per_request")
    @classmethod
    def _non_negative(cls, value: float | str) -> float | str:
        if not isinstance(value, str) and value < 0:
            raise ValueError(f"per-request step cost {value} s must be >= 0")
        return value


class ServingConfig(StrictModel):
    """Edge language-model serving: accelerators, parallelism, batch, efficiency."""

    hardware: str = "a100-80gb-sxm"
    gpus: int = Field(4, ge=1, description="GPUs of the edge server, shared with detection")
    batch: int = Field(1, ge=1, description="sequences per decode step the cost is charged at")
    efficiency: str | EfficiencyConfig = Field(
        "calibrated",
        description="'calibrated': each model the calibration group of its family (text / "
        "vision) on `stack`; a group name of compute/data/calibration_groups.yaml: that "
        "group for every model; or explicit {compute, bandwidth, ttft_overhead}",
    )
    stack: str | None = Field(
        None,
        description="serving stack the 'calibrated' groups are chosen for (vllm, "
        "tensorrt-llm); none: the family groups pooled over stacks",
    )
    efficiency_scale: EfficiencyScale = EfficiencyScale()
    memory_usable_fraction: float = Field(0.9, gt=0, le=1)
    tensor_parallel: dict[str, int] = Field(
        default_factory=dict,
        description="model -> tensor-parallel degree (default: smallest "
        "power of two that holds the weights)",
    )
    measured: dict[str, MeasuredInference] = Field(default_factory=dict)
    batching: BatchingConfig = BatchingConfig()

    @model_serializer(mode="wrap")
    def _omit_default_batching(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        # the exclusive default is left out, so that runs from before the option keep
        # their resolved scenario and its hash
        return omit_unset(handler(self), self.batching == BatchingConfig(), ("batching",))

    @field_validator("efficiency")
    @classmethod
    def _known_group(cls, value: str | EfficiencyConfig) -> str | EfficiencyConfig:
        if isinstance(value, str) and value != "calibrated":
            from gocfdr_des.compute.calibration import calibration_groups

            if value not in calibration_groups():
                known = ", ".join(["calibrated", *sorted(calibration_groups())])
                raise ValueError(f"unknown calibration group {value!r} (known: {known})")
        return value

    @field_validator("stack")
    @classmethod
    def _known_stack(cls, value: str | None) -> str | None:
        if value is not None:
            from gocfdr_des.compute.calibration import calibration_groups

            stacks = sorted({g.stack for g in calibration_groups().values() if g.stack})
            if value not in stacks:
                raise ValueError(f"unknown serving stack {value!r} (known: {', '.join(stacks)})")
        return value

    @field_validator("tensor_parallel")
    @classmethod
    def _positive(cls, degrees: dict[str, int]) -> dict[str, int]:
        for model, tp in degrees.items():
            if tp < 1:
                raise ValueError(f"tensor-parallel degree {tp} of {model!r} must be >= 1")
        return degrees


class TokensConfig(StrictModel):
    chars_per_token: float = Field(4.0, gt=0, description="estimate when no tokenizer is given")
    tokenizer: str | None = Field(None, description="local tokenizer.json (or its directory)")


class TaskObject(StrictModel):
    name: str = Field(description="required; as in the triplets")
    position_m: tuple[LengthM, LengthM, LengthM] = Field(
        alias="position", description="required; [x, y, z] centre"
    )
    size_m: tuple[LengthM, LengthM, LengthM] = Field(
        alias="size", description="required; [x, y, z] extent"
    )
    task_relevant: bool = True


class TaskConfig(StrictModel):
    """A robotic task as the frameworks see it: its scene, motions and recovery motions."""

    description: str = Field(description="required; the task in words, as prompts see it")
    robots: int = Field(1, ge=1)
    motion_duration_s: DurationS = Field(
        alias="motion_duration", gt=0, description="required; duration of one motion"
    )
    triplets: list[tuple[str, str, str]] = Field(
        min_length=1, description="required; 3D-SG at the fault, [subject, relation, object]"
    )
    objects: list[TaskObject] = Field(min_length=1, description="required; objects of the scene")
    recovery_execution: dict[FaultType, StageCost] = Field(
        description="required; duration of the recovery motion per fault type (t_exe)"
    )
    recovery_actions: dict[FaultType, int] = Field(
        default_factory=lambda: {"object_drop": 3, "placement_noise": 3, "external_disturbance": 2},
        description="symbolic actions in a recovery plan",
    )

    @field_validator("recovery_execution")
    @classmethod
    def _all_faults(cls, costs: dict[str, object]) -> dict[str, object]:
        missing = [f for f in FAULT_TYPES if f not in costs]
        if missing:
            raise ValueError(f"recovery_execution needs a duration for {missing}")
        return costs


class GocConfig(StrictModel):
    """GoC (Sec. III-C, IV): 3D-SG detection, SLM recovery, digital-twin verification."""

    offloading: Literal["auto", "local_task", "local_motion", "edge"] = Field(
        "auto", description="Algorithm 1 at the point's bandwidth, or a fixed scheme"
    )
    task_model: str = "llama-3.2-1b-instruct"
    motion_model: str = "llama-3.2-11b-vision-instruct"
    digital_twin: bool = True
    dt_verification_s: DurationS = Field(
        0.002, alias="dt_verification", ge=0, description="twin reconstruction + one check (<2 ms)"
    )
    round_success_probability: float = Field(
        0.6,
        gt=0,
        le=1,
        description="a motion-level recovery proposal is valid: it verifies "
        "in the twin, or, without the twin, succeeds when executed",
    )
    max_rounds: int = Field(8, ge=1)
    edge_points: bool = Field(True, description="false: uplink the full point cloud instead")
    scene_graph: Literal["3d", "2d"] = "3d"
    waypoints: int = Field(8, ge=1, description="waypoints in a motion-level recovery")
    prompt_points_per_object: int = Field(
        16, ge=1, description="edge points per task-relevant object written into the prompt"
    )
    detection_probability: Probability = Field(
        Probability(),
        description="per processed frame (assumed); fdr.detection replaces it for the 3D-SG "
        "with the measured one",
    )
    attempt_success_probability: Probability = Probability(task=1.0, motion=1.0)
    teacher: str | None = Field(None, description="API teacher queried on an invalid output")
    invalid_output_probability: float = Field(
        0.0,
        ge=0,
        le=1,
        description="a task-level answer is unusable: the teacher answers instead, or, "
        "without one, nothing is executed and the fault re-opens",
    )
    invalid_output_from: str | None = Field(
        None,
        description="a co-simulation run folder (relative to the scenario file) whose GoC "
        "episodes ran a recovery model: its in-loop invalid-answer fraction replaces "
        "invalid_output_probability (gocfdr_des/scenario/model_validity.py)",
    )

    @model_validator(mode="after")
    def _one_invalid_source(self) -> GocConfig:
        if self.invalid_output_from is not None:
            if self.invalid_output_probability != 0.0:
                raise ValueError(
                    f"invalid_output_probability {self.invalid_output_probability} and "
                    "invalid_output_from both set: give one (the run's measured fraction, "
                    "or a number)"
                )
            model_validity(self.invalid_output_from)  # an unreadable run fails here
        return self

    def invalid_output(self) -> float:
        """The per-call probability of an unusable task-level answer: measured
        (``invalid_output_from``) or as given."""
        if self.invalid_output_from is None:
            return self.invalid_output_probability
        return model_validity(self.invalid_output_from).invalid_fraction


class BaselineConfig(StrictModel):
    """What both constraint-based baselines share (Sec. III-B): Llama-3.2-90B everywhere."""

    checker: str = "llama-3.2-90b-vision-instruct"
    planner: str = "llama-3.2-90b-vision-instruct"
    check_rate_hz: FrequencyHz = Field(1.0, alias="check_rate", gt=0)
    constraints_per_motion: int = Field(4, ge=1)
    detection_probability: Probability = Probability()
    attempt_success_probability: Probability = Probability()
    replan_actions: int = Field(4, ge=1, description="actions in a replanned motion sequence")


class TextualConfig(BaselineConfig):
    """Textual constraints: RGB frames to a VLM (Sec. III-B1)."""

    image_format: Literal["raw", "jpeg"] = "jpeg"
    jpeg_compression_ratio: float = Field(
        10.0, ge=1, description="raw RGB bytes / JPEG bytes (assumed) when jpeg_from: ratio"
    )
    jpeg_from: Literal["ratio", "measured"] = Field(
        "ratio",
        description="ratio: the JPEG is the raw RGB over jpeg_compression_ratio and takes "
        "hardware.ue.stages.jpeg_encoding; measured: the bytes and mean encode time "
        "measured by gocfdr profile (representations.from_profile's rgb_jpeg)",
    )

    @model_serializer(mode="wrap")
    def _omit_default_jpeg_source(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        return omit_unset(handler(self), self.jpeg_from == "ratio", ("jpeg_from",))


class SpatialConfig(BaselineConfig):
    """Spatial constraints (ReKep-style): UE keypoints, VLM-written constraint functions."""

    check_rate_hz: FrequencyHz = Field(30.0, alias="check_rate", gt=0)
    keypoint_bytes: int = Field(16, ge=1, description="per keypoint: id + float32 x, y, z")
    constraint_evaluation_s: DurationS = Field(0.001, alias="constraint_evaluation", ge=0)


class CommandsConfig(StrictModel):
    stop_text: str = '{"command": "stop"}'


class FdrConfig(StrictModel):
    """Fault detection and recovery (Sec. III-E): the framework, task and fault of a point,
    the detection checks, the language-model serving and the recovery protocol."""

    framework: FrameworkId = "goc"
    variant: str = Field("", description="a label for ablation settings, copied to outputs")
    task: str = Field(description="required; the task of this point, a key of tasks")
    fault: FaultType = Field(description="required; the fault type of this point")
    tasks: dict[str, TaskConfig] = Field(
        min_length=1, description="required; task name -> task, or a YAML file of them"
    )
    serving: ServingConfig = ServingConfig()
    tokens: TokensConfig = TokensConfig()
    commands: CommandsConfig = CommandsConfig()
    goc: GocConfig = GocConfig()
    textual_constraint: TextualConfig = TextualConfig()
    spatial_constraint: SpatialConfig = SpatialConfig()
    max_attempts: int = Field(3, ge=1, description="recoveries of one fault before giving up")
    recovery_motions: str | None = Field(
        None,
        description="index.csv of recovery-motion durations measured in the co-simulation "
        "(gocfdr cosim export-motions), relative to the scenario file; t_exe of a (task, "
        "fault, framework) it lists is resampled from them, else the task's "
        "recovery_execution holds",
    )
    arrivals: dict[FaultType, FaultsConfig] = Field(
        default_factory=dict,
        description="arrival process per fault type (default: cell.faults, or the single "
        "fault at simulation.fault_time)",
    )
    detection: DetectionConfig | None = Field(
        None,
        description="GoC's per-frame detection probability measured: derived from an "
        "accuracy.json (gocfdr_des.scenario.detection_schema); unset: goc.detection_probability",
    )

    @model_validator(mode="after")
    def _task_known(self) -> FdrConfig:
        if self.task not in self.tasks:
            import difflib

            hint = difflib.get_close_matches(self.task, list(self.tasks), n=1)
            tip = f"; did you mean '{hint[0]}'?" if hint else ""
            raise ValueError(f"task {self.task!r} is not among tasks {sorted(self.tasks)}{tip}")
        scene_graph = framework_named(self.framework).builds_scene_graph
        if self.goc.scene_graph == "2d" and self.level == "motion" and scene_graph:
            raise ValueError("the 2D-SG ablation covers task-level faults only (Sec. V-E)")
        if self.detection is not None:
            try:
                self.measured_detection()
            except ValueError as error:
                raise ValueError(f"detection: {error}") from None
        return self

    @model_serializer(mode="wrap")
    def _omit_unset_detection(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        return omit_unset(handler(self), self.detection is None, ("detection",))

    def measured_detection(self) -> MeasuredDetection | None:
        """GoC's measured detection / false-alarm probability of this point's fault type
        and task (``detection`` set), else None."""
        if self.detection is None:
            return None
        return measured_detection(self.detection, self.fault, self.task)

    @field_validator("recovery_motions")
    @classmethod
    def _index_readable(cls, path: str | None) -> str | None:
        if path is not None:
            read_motion_index(path)  # a missing file, column or samples file fails here
        return path

    @property
    def level(self) -> str:
        return FAULT_LEVEL[self.fault]

    def motion_entry(self) -> MotionEntry | None:
        """The measured recovery motions of this point's (task, fault, framework), if the
        index lists them."""
        if self.recovery_motions is None:
            return None
        return read_motion_index(self.recovery_motions).get((self.task, self.fault, self.framework))

    def execution_cost(self) -> StageCost:
        """``t_exe`` of this point: the co-simulation's measured durations where
        ``recovery_motions`` lists the key, else the task's ``recovery_execution``."""
        entry = self.motion_entry()
        if entry is None:
            return self.task_config.recovery_execution[self.fault]
        return StageCostConfig(dist="empirical", file=str(entry.path))

    def execution_source(self) -> str:
        """Where ``t_exe`` comes from, in words (for the reports)."""
        entry = self.motion_entry()
        if entry is None:
            return "assumed (tasks' recovery_execution)"
        return f"measured in {entry.source} (n={entry.n})"

    @property
    def task_config(self) -> TaskConfig:
        return self.tasks[self.task]

    def execution_mean_s(self) -> float:
        return cost_mean_s(self.execution_cost())
