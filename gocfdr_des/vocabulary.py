"""The simulator's vocabulary, defined once: stages (paper Sec. III-C, Table II), the
detection schemes (Sec. IV-C), fault types and levels (Sec. V-A), FDR-time categories
(Sec. III-E) and edge-GPU priorities.

A scheme is declarative: an ordered list of steps, each a compute stage on a device or a
transfer on the uplink, and whether it runs for every frame or only for the frame that
shows the fault (GoC transmits only when the 3D-SG shows an unexpected change, Sec. III-C).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

#: compute stages, in pipeline order, with the label Table II gives them
STAGE_LABELS: dict[str, str] = {
    "segmentation": "Object Detection and Segmentation",
    "back_projection": "Back Projection",
    "sg_extraction": "3D-SG Extraction",
    "edge_point_extraction": "Edge Point Extraction",
}
#: device stages of the baseline frameworks and ablations (Sec. III-B, V-E); not in Table II
FRAMEWORK_STAGE_LABELS: dict[str, str] = {
    "keypoint_extraction": "Keypoint Extraction (DINOv2 + SAM + k-means)",
    "sg2d_extraction": "2D-SG Extraction (Faster R-CNN)",
    "jpeg_encoding": "JPEG Encoding",
}
DEVICE_STAGES: tuple[str, ...] = (*STAGE_LABELS, *FRAMEWORK_STAGE_LABELS)
UPLINK_STAGE = "uplink"
END_TO_END_STAGE = "end_to_end"
FRAME_WAIT_STAGE = "frame_wait"
QUEUEING_STAGE = "queueing"

Location = Literal["ue", "uplink", "edge", "edge_cpu"]
When = Literal["always", "on_fault"]
SchemeId = Literal["local_task", "local_motion", "edge"]
SCHEME_IDS: tuple[str, ...] = ("local_task", "local_motion", "edge")
SCHEME_LABELS: dict[str, str] = {
    "local_task": "Local Computing for Task-level Fault",
    "local_motion": "Local Computing for Motion-level Fault",
    "edge": "Edge Computing",
}
#: which fault level each scheme serves (edge serves both, Sec. IV-C)
SCHEME_FAULT_LEVELS: dict[str, tuple[str, ...]] = {
    "local_task": ("task",),
    "local_motion": ("motion",),
    "edge": ("task", "motion"),
}


@dataclass(frozen=True)
class Step:
    """One step of a scheme: a compute ``stage`` at ``location`` or an uplink of ``payload``."""

    stage: str
    location: Location
    when: When = "always"
    payload: str | None = None  # representation name, for uplink steps

    @property
    def is_transfer(self) -> bool:
        return self.location == "uplink"


_EXTRACTION = ("segmentation", "back_projection", "sg_extraction")

#: Sec. IV-C: the three detection schemes as pipelines of steps
SCHEMES: dict[str, tuple[Step, ...]] = {
    "local_task": (
        *(Step(stage, "ue") for stage in _EXTRACTION),
        Step(UPLINK_STAGE, "uplink", "on_fault", payload="scene_graph"),
    ),
    "local_motion": (
        *(Step(stage, "ue") for stage in _EXTRACTION),
        Step("edge_point_extraction", "ue", "on_fault"),
        Step(UPLINK_STAGE, "uplink", "on_fault", payload="edge_points"),
    ),
    "edge": (
        Step(UPLINK_STAGE, "uplink", payload="raw"),
        *(Step(stage, "edge") for stage in _EXTRACTION),
        Step("edge_point_extraction", "edge", "on_fault"),
    ),
}


def required_stages(scheme: str, location: Location) -> list[str]:
    """Compute stages ``scheme`` runs at ``location``."""
    return [s.stage for s in SCHEMES[scheme] if s.location == location]


#: FDR-time categories of the stacked breakdown, in stacking order (Sec. III-E)
FDR_CATEGORIES: tuple[str, ...] = (
    "detection",
    "transmission",
    "queueing",
    "inference",
    "digital_twin",
    "execution",
)
_AFTER_VERDICT_CATEGORY = {
    "uplink": "transmission",
    "downlink": "transmission",
    "edge_point_extraction": "digital_twin",
    "dt_verification": "digital_twin",
    "inference": "inference",
    "teacher_inference": "inference",
    "execution": "execution",
}


def fdr_category(stage: str, before_verdict: bool) -> str:
    """Category of a stage's service time: everything up to the verdict is detection (frame
    wait, extraction, check uploads and checks); after it, the representation uplink and
    the command downlink are transmission, edge-point extraction and twin verification
    digital twin (``t_dt``), model rounds inference and the recovery motion execution.
    Waiting for a device is always queueing."""
    if before_verdict:
        return "detection"
    return _AFTER_VERDICT_CATEGORY.get(stage, "detection")


FrameworkId = Literal["goc", "textual_constraint", "spatial_constraint"]
RecoveryObservation = Literal["scene_graph", "keypoints", "text"]


@dataclass(frozen=True)
class Framework:
    """What an FDR framework is, as every layer decides on it (paper Sec. III-B, III-C, V-B).

    The registry :data:`FRAMEWORKS` is the one place that names a framework; the layers
    above read these facts (and :mod:`gocfdr_des.frameworks.registry` adds the behaviour:
    the detection plan, the observation and the recovery prompt), never the name.
    """

    name: str  # the ``fdr.framework`` value and the name of its settings section
    label: str  # as the paper names it
    proposed: bool  # the paper's framework (GoC) rather than a baseline
    recovery_observation: RecoveryObservation  # what its recovery prompt carries of the scene
    twin_verified: bool  # motion-level proposals verified in the digital twin, with feedback
    recovery_information: str  # what its task-level planner sees under ``representation``
    tunable_roles: tuple[str, ...] = ()  # settings keys a fine-tuned SLM adapter may fill

    @property
    def builds_scene_graph(self) -> bool:
        """It extracts a scene graph on the UE (so the 2D-SG ablation applies, Sec. V-E)."""
        return self.recovery_observation == "scene_graph"


#: the frameworks of the paper: GoC (Sec. III-C, IV) and the two baselines (Sec. III-B)
FRAMEWORKS: dict[str, Framework] = {
    "goc": Framework(
        name="goc",
        label="GoC-FDR",
        proposed=True,
        recovery_observation="scene_graph",
        twin_verified=True,
        recovery_information="3D-SG + edge-point contours (the physics state)",
        tunable_roles=("task_model",),
    ),
    "textual_constraint": Framework(
        name="textual_constraint",
        label="Textual constraints (VLM checker)",
        proposed=False,
        recovery_observation="text",
        twin_verified=False,
        recovery_information="a scene description (names, positions rounded to "
        "cosim.text_description.position_resolution, support relations; no extents, no yaw)",
    ),
    "spatial_constraint": Framework(
        name="spatial_constraint",
        label="Spatial constraints (keypoints, ReKep-style)",
        proposed=False,
        recovery_observation="keypoints",
        twin_verified=False,
        recovery_information="keypoints only (no extents, no yaw)",
    ),
}
FRAMEWORK_IDS: tuple[str, ...] = tuple(FRAMEWORKS)
PROPOSED_FRAMEWORK: str = next(f.name for f in FRAMEWORKS.values() if f.proposed)
"""The name of the paper's framework, the one every baseline is compared with."""


def framework_named(name: str) -> Framework:
    """The registered framework ``name`` (``fdr.framework``)."""
    if name not in FRAMEWORKS:
        raise ValueError(f"unknown framework {name!r}; expected one of {list(FRAMEWORKS)}")
    return FRAMEWORKS[name]


FaultLevel = Literal["task", "motion"]
FaultType = Literal["object_drop", "placement_noise", "external_disturbance"]
FAULT_TYPES: tuple[FaultType, ...] = ("object_drop", "placement_noise", "external_disturbance")
#: Sec. V-A: object drops and placement noise are task-level, disturbances motion-level
FAULT_LEVEL: dict[str, FaultLevel] = {
    "object_drop": "task",
    "placement_noise": "task",
    "external_disturbance": "motion",
}

RecoveryInformation = Literal["full_state", "representation"]
"""``cosim.recovery_information``: what the task-level recovery planner sees (the physics
state for every framework, or only what the framework's own representation carries;
:mod:`gocfdr_des.cosim.planners.observations`)."""


def recovery_information_source(framework: str, information: str) -> str:
    """What ``framework``'s task-level recovery planner sees under ``information``."""
    if information == "full_state":
        return "the physics state (full_state: every framework)"
    return framework_named(framework).recovery_information


FINE_TUNED_SLMS: tuple[str, ...] = ("smollm2-135m-recovery",)
"""The fine-tuned recovery SLMs a scenario may name (``cosim.recovery_model``,
``fdr.goc.task_model``): each is a committed LoRA adapter (:mod:`gocfdr_des.slm.registry`
maps the name to its folder) and a model card of :mod:`gocfdr_des.compute`."""


#: edge-GPU queue priorities (lower is served first): recovery requests ahead of checks
RECOVERY_PRIORITY = 0
CHECK_PRIORITY = 1


Relation = Literal["grasped by", "inside", "standing on", "touching", "next to"]
RELATIONS: tuple[Relation, ...] = ("grasped by", "inside", "standing on", "touching", "next to")
"""The undirected spatial relations of a 3D scene graph (Sec. III-C), strongest first (one
relation per node pair)."""
