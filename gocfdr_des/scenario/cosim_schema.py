"""The ``cosim:`` section: run each FDR point as MuJoCo co-simulated episodes.

With it, every run of a point is one episode of ``fdr.task`` in physics under
``fdr.framework``: a fault drawn from ``faults`` at a time drawn from ``fault_window``, the
framework's detection and recovery timing from the FDR model, and success, collisions and
FDR time measured in simulation time.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import (
    Field,
    SerializationInfo,
    SerializerFunctionWrapHandler,
    field_validator,
    model_serializer,
    model_validator,
)

from gocfdr_des.scenario.base import StrictModel
from gocfdr_des.scenario.detection_schema import (
    SceneGraphSourceConfig,
    accuracy_file,
    omit_unset,
)
from gocfdr_des.scenario.perception_schema import RgbdCameraConfig
from gocfdr_des.scenario.quantities import DurationS, LengthM
from gocfdr_des.vocabulary import (
    FAULT_LEVEL,
    FINE_TUNED_SLMS,
    FaultType,
    FrameworkId,
    RecoveryInformation,
)


class PerceptionNoiseConfig(StrictModel):
    """False positives / negatives of the scene graph (0 = exact geometry): one rate for
    every relation, or per relation (and fault state) from a measured ``accuracy.json``
    (``from_accuracy``, relative to the scenario file;
    :func:`gocfdr_des.scenario.detection_schema.noise_from_accuracy`)."""

    false_positive: float = Field(0.0, ge=0, le=1)
    false_negative: float = Field(0.0, ge=0, le=1)
    from_accuracy: str | None = Field(
        None,
        description="accuracy.json of the scene-graph network: per-relation rates "
        "fn / (tp + fn) and fp / (fp + tn) (frames in the episode's fault state once the "
        "fault has occurred, fault-free frames before); the frameworks listed get this "
        "noisy graph and a per-check detection draw of 1 (the graph's errors are their "
        "detection errors)",
    )
    by_fault: bool = Field(True, description="from_accuracy: per fault state where given")
    frameworks: list[FrameworkId] = Field(
        default_factory=lambda: ["goc"],
        description="from_accuracy: the frameworks whose checks run the scene-graph "
        "network (the baselines' VLM checks do not)",
    )

    @field_validator("from_accuracy")
    @classmethod
    def _accuracy_readable(cls, path: str | None) -> str | None:
        if path is not None:
            accuracy_file(path)  # names the file and the key of a bad count
        return path

    @model_validator(mode="after")
    def _one_source(self) -> PerceptionNoiseConfig:
        if self.from_accuracy is not None and (self.false_positive or self.false_negative):
            raise ValueError(
                "give either false_positive / false_negative or from_accuracy, not both"
            )
        return self

    @model_serializer(mode="wrap")
    def _omit_unset_accuracy(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        return omit_unset(
            handler(self), self.from_accuracy is None, ("from_accuracy", "by_fault", "frameworks")
        )


class RenderConfig(StrictModel):
    episodes: int = Field(
        1, ge=0, description="replication-0 episodes rendered (one per framework, first task)"
    )
    width: int = Field(400, ge=64, le=1280)
    height: int = Field(300, ge=48, le=960)
    gif_fps: float = Field(5.0, gt=0, le=30)


class TwinConfig(StrictModel):
    """The digital twin's geometry: exact boxes, or contour prisms from the scene
    camera's depth (see :mod:`gocfdr_des.cosim.contour_twin`)."""

    geometry: Literal["boxes", "contours"] = Field(
        "boxes",
        description="boxes: the bodies' exact AABBs; contours: B-spline contours of the edge "
        "points back-projected from the rgbd camera's noisy depth with the true masks "
        "(camera: cosim.camera, or its defaults); every verification is also made on the "
        "boxes and the disagreements are counted",
    )
    voxel_m: LengthM = Field(0.005, alias="voxel", gt=0, description="voxel decimation edge")
    edge_points: int = Field(512, gt=0, description="edge points per object (top-k)")


class TextDescriptionConfig(StrictModel):
    """The textual baseline's scene description under ``recovery_information:
    representation`` (see :mod:`gocfdr_des.cosim.frame_description`): object names,
    horizontal positions from the rendered frame rounded to ``position_resolution``, and
    support and grasp relations, as the project's perception reads them off the frame."""

    position_resolution_m: LengthM = Field(
        0.10,
        alias="position_resolution",
        ge=0.01,
        le=1.0,
        description="the description's positions rounded to this (a VLM's 'about 40 cm'; "
        "whole centimetres at least); camera: cosim.camera, or its defaults",
    )
    perception: Literal["pipeline", "truth"] = Field(
        "pipeline",
        description="what reads the frame: pipeline (the trained segmentation and "
        "scene-graph networks: models/perception, or cosim.scene_graph.weights) or truth "
        "(the renderer's masks and the physics scene graph)",
    )


class FactoryConfig(StrictModel):
    """Many robot cells in one co-simulation (:mod:`gocfdr_des.cosim.factory`): each cell
    its own MuJoCo world and UE, all on one uplink, one downlink and one edge GPU pool."""

    cells: int = Field(ge=1, le=64, description="required; robot cells of the factory, 1 to 64")
    tasks: list[str] = Field(
        default_factory=list,
        description="task of cell c: tasks[c mod len(tasks)] (empty: fdr.task in every cell)",
    )
    spacing_m: LengthM = Field(
        10.0, alias="spacing", gt=0, description="pitch of the square grid the cells stand on"
    )
    height_difference_m: LengthM = Field(
        6.5,
        alias="height_difference",
        ge=0,
        description="access point above the UEs (TR 38.901 InF: h_BS 8 m, h_UT 1.5 m)",
    )
    deadline_s: DurationS = Field(
        30.0, alias="deadline", gt=0, description="an FDR time past it is a deadline miss"
    )

    @field_validator("tasks")
    @classmethod
    def _known_tasks(cls, tasks: list[str]) -> list[str]:
        from gocfdr_des.world.task.specs import TASK_NAMES

        for task in tasks:
            if task not in TASK_NAMES:
                raise ValueError(f"unknown task {task[:60]!r} (known: {', '.join(TASK_NAMES)})")
        return tasks


class CosimConfig(StrictModel):
    """Run each FDR point as MuJoCo episodes on the SimPy clock: the faults drawn, the
    episodes, rendering and the twin's geometry."""

    faults: list[FaultType] = Field(
        min_length=1, description="required; fault types, one per run, drawn uniformly"
    )
    fault_window_s: tuple[DurationS, DurationS] = Field((3.0, 15.0), alias="fault_window")
    control_period_s: DurationS = Field(0.01, alias="control_period", gt=0)
    horizon_s: DurationS = Field(180.0, alias="horizon", gt=0)
    max_step_s: DurationS = Field(30.0, alias="max_step", gt=0)
    disturbance_dwell_s: DurationS | None = Field(3.0, alias="disturbance_dwell", ge=0)
    disturbance_mode: Literal["intercept", "obstruct", "remove"] = Field(
        "intercept",
        description="the human steps into the transport path, walks to the end "
        "of the current segment, or takes the next object away",
    )
    perception_noise: PerceptionNoiseConfig = PerceptionNoiseConfig()
    recovery_information: RecoveryInformation = Field(
        "full_state",
        description="what the task-level recovery planner sees: the physics state (every "
        "framework), or only what the framework's representation carries (GoC: 3D-SG + "
        "contours; spatial: keypoints; textual: text), cosim/planners/observations.py",
    )
    recovery_model: str | None = Field(
        None,
        description="a fine-tuned recovery SLM (vocabulary.FINE_TUNED_SLMS) whose own commands "
        "GoC's task-level recovery executes in physics; the edge time of each call stays "
        "fdr.goc.task_model's inference cost. None: the symbolic replanner plans",
    )
    render: RenderConfig = RenderConfig()
    camera: RgbdCameraConfig | None = Field(
        None, description="the cells' RGB-D camera (perception); none: not used"
    )
    scene_graph: SceneGraphSourceConfig | None = Field(
        None,
        description="physics (default) or the real perception pipeline on rendered frames "
        "(gocfdr_des.scenario.detection_schema.SceneGraphSourceConfig)",
    )
    twin: TwinConfig = TwinConfig()
    text_description: TextDescriptionConfig = TextDescriptionConfig()
    false_alarms: Literal["act", "count"] = Field(
        "act",
        description="a check that shows a fault the physics does not have: act (the stop, "
        "the recovery model's round and the resume, as the real system; "
        "gocfdr_des/cosim/false_alarm_response.py) or count it only",
    )
    factory: FactoryConfig | None = Field(
        None, description="run every replication as a factory of many cells (none: one cell)"
    )

    @model_serializer(mode="wrap")
    def _omit_unset_perception(
        self, handler: SerializerFunctionWrapHandler, info: SerializationInfo
    ) -> dict[str, object]:
        """Leave ``camera`` out of dumps when it is not given and ``twin`` when it is the
        default (boxes), so the resolved scenario (and its provenance hash) of every
        scenario without them stays as it was."""
        dumped = handler(self)
        if self.camera is None:
            dumped.pop("camera", None)
        if self.scene_graph is None:  # perc-detect: likewise the unset scene-graph source
            dumped.pop("scene_graph", None)
        if self.twin == TwinConfig():
            dumped.pop("twin", None)
        if self.text_description == TextDescriptionConfig():
            dumped.pop("text_description", None)
        if self.false_alarms == "act":
            dumped.pop("false_alarms", None)
        if self.recovery_model is None:
            dumped.pop("recovery_model", None)
        if self.factory is None:
            dumped.pop("factory", None)
        return dumped

    @field_validator("recovery_model")
    @classmethod
    def _fine_tuned(cls, name: str | None) -> str | None:
        if name is not None and name not in FINE_TUNED_SLMS:
            raise ValueError(
                f"{name[:60]!r} is no fine-tuned recovery SLM; use one of "
                + ", ".join(FINE_TUNED_SLMS)
            )
        return name

    @model_validator(mode="after")
    def _errors_counted_once(self) -> CosimConfig:
        """A framework's perception errors come from one place: the pipeline's scene graph
        or the measured noise on the physics one."""
        source, noise = self.scene_graph, self.perception_noise
        if source is not None and source.source == "pipeline":
            both = [f for f in source.frameworks if noise.from_accuracy and f in noise.frameworks]
            if both or noise.false_positive or noise.false_negative:
                raise ValueError(
                    "scene_graph.source: pipeline carries the perception errors itself; "
                    "perception_noise would add more (leave it unset)"
                )
        return self

    @model_validator(mode="after")
    def _one_level(self) -> CosimConfig:
        levels = {FAULT_LEVEL[f] for f in self.faults}
        if len(levels) > 1:
            raise ValueError(
                f"faults {self.faults} mix task- and motion-level faults; a batch "
                "covers one fault level"
            )
        if self.recovery_model is not None and levels != {"task"}:
            raise ValueError(
                f"recovery_model {self.recovery_model!r} answers task-level recoveries; "
                f"faults {self.faults} are motion-level (the waypoint replanner plans them)"
            )
        lo, hi = self.fault_window_s
        if not 0 <= lo <= hi:
            raise ValueError(f"fault_window [{lo:g}, {hi:g}] s must satisfy 0 <= start <= end")
        return self

    @property
    def level(self) -> str:
        return FAULT_LEVEL[self.faults[0]]
