"""The settings of one co-simulation point's episodes (:class:`EpisodeConfig`), built once
from the validated scenario: timing, serving, disturbance, the perception error model
(assumed, or measured from an accuracy table) and the scene-graph source."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from gocfdr_des.errors import ScenarioError
from gocfdr_des.scenario.cosim_schema import TextDescriptionConfig, TwinConfig
from gocfdr_des.scenario.detection_schema import SceneGraphSourceConfig
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.world.scene_graph import PerceptionNoise
from gocfdr_des.world.triplets import RELATIONS

if TYPE_CHECKING:
    from gocfdr_des.scenario.perception_schema import RgbdCameraConfig


@dataclass(frozen=True)
class EpisodeConfig:
    """The settings of a point's episodes, built once from the validated scenario."""

    network: ScenarioSpec  # the cell the framework runs on: channel, hardware, camera
    task: str
    control_period_s: float
    horizon_s: float
    max_step_s: float
    max_attempts: int
    edge_gpus: int
    disturbance_mode: str
    disturbance_dwell_s: float | None
    perception_noise: PerceptionNoise | None
    media_size: tuple[int, int, float]  # width, height (pixels), GIF frames per second
    recovery_information: str = "full_state"  # cosim.recovery_information
    monitor_s: float = 4.0
    max_wait_s: float = 15.0
    twin: TwinConfig = field(default_factory=TwinConfig)  # the twin's geometry (boxes unless set)
    camera: RgbdCameraConfig | None = None  # the rgbd camera of the contours twin
    false_alarms: str = "act"  # cosim.false_alarms: act on them, or count them only
    # the textual baseline's scene description (cosim.text_description)
    text_description: TextDescriptionConfig = field(default_factory=TextDescriptionConfig)
    # cosim.perception_noise.from_accuracy: the measured noise per fault state (None: the
    # fault-free frames', a fault type: its frames') for the frameworks that run the net
    measured_noise: dict[str | None, PerceptionNoise] | None = None
    measured_frameworks: tuple[str, ...] = ()
    scene_graph_source: SceneGraphSourceConfig | None = None  # cosim.scene_graph

    def measured_for(self, framework: str) -> bool:
        """Whether ``framework``'s scene graph carries the measured noise (its checks then
        draw no separate detection probability: the graph's errors are theirs)."""
        return self.measured_noise is not None and framework in self.measured_frameworks

    @classmethod
    def from_spec(cls, spec: ScenarioSpec) -> EpisodeConfig:
        cosim, fdr = spec.cosim, spec.fdr
        assert cosim is not None and fdr is not None  # the scenario's validation checked
        noise = cosim.perception_noise
        perception = None
        if noise.false_positive or noise.false_negative:
            perception = PerceptionNoise(  # one rate for every relation
                dict.fromkeys(RELATIONS, noise.false_positive),
                dict.fromkeys(RELATIONS, noise.false_negative),
            )
        measured = None
        if noise.from_accuracy is not None:
            measured = _measured_noise(spec)
        render = cosim.render
        return cls(
            network=spec,
            task=fdr.task,
            control_period_s=cosim.control_period_s,
            horizon_s=cosim.horizon_s,
            max_step_s=cosim.max_step_s,
            max_attempts=fdr.max_attempts,
            edge_gpus=fdr.serving.gpus,
            disturbance_mode=cosim.disturbance_mode,
            disturbance_dwell_s=cosim.disturbance_dwell_s,
            perception_noise=perception,
            media_size=(render.width, render.height, render.gif_fps),
            recovery_information=cosim.recovery_information,
            measured_noise=measured,
            measured_frameworks=tuple(noise.frameworks),
            scene_graph_source=_scene_graph_source(spec),
            twin=cosim.twin,
            camera=cosim.camera,
            text_description=cosim.text_description,
            false_alarms=cosim.false_alarms,
        )


def _scene_graph_source(spec: ScenarioSpec) -> SceneGraphSourceConfig | None:
    """``cosim.scene_graph``, refused beside ``fdr.detection`` for a pipeline framework
    (the pipeline's errors would be counted twice)."""
    cosim, fdr = spec.cosim, spec.fdr
    assert cosim is not None and fdr is not None
    source = cosim.scene_graph
    if source is not None and fdr.detection is not None and source.runs_pipeline(fdr.framework):
        raise ScenarioError(
            "fdr.detection and cosim.scene_graph.source: pipeline would count the perception "
            "errors twice (once in the pipeline's graph, once per check); keep one",
            path="cosim.scene_graph.source",
        )
    return source


def _measured_noise(spec: ScenarioSpec) -> dict[str | None, PerceptionNoise]:
    """The co-simulation's noise per fault state from ``cosim.perception_noise
    .from_accuracy`` (:func:`~gocfdr_des.scenario.detection_schema.noise_from_accuracy`)."""
    from gocfdr_des.scenario.detection_schema import noise_from_accuracy

    cosim, fdr = spec.cosim, spec.fdr
    assert cosim is not None and fdr is not None and cosim.perception_noise.from_accuracy
    noise = cosim.perception_noise
    if fdr.detection is not None and fdr.framework in noise.frameworks:
        raise ScenarioError(
            "fdr.detection and cosim.perception_noise.from_accuracy would count the measured "
            "errors twice (once in the scene graph, once per check); keep one",
            path="cosim.perception_noise.from_accuracy",
        )
    path = noise.from_accuracy
    assert path is not None
    return {
        fault: noise_from_accuracy(path, fault, by_fault=noise.by_fault)
        for fault in (None, *cosim.faults)
    }
