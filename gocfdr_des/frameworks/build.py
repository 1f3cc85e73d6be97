"""Build the :class:`FrameworkPlan` of a scenario point's ``fdr`` section.

GoC (Sec. III-C, IV): the detection scheme of the fault's level by Algorithm 1 (or fixed),
3D-SG checks on every processed frame, the representation uplinked only on a fault, the SLM
(1B task-level, 11B motion-level with digital-twin rounds). Textual constraints (Sec.
III-B1): RGB frames at ``check_rate`` to the 90B VLM, which checks the LLM-written
constraints; the LLM replans. Spatial constraints (Sec. III-B2): keypoints extracted on the
UE, constraint functions written once per motion by the VLM and evaluated at the edge; the
LLM replans.
"""

from __future__ import annotations

from typing import Any

from gocfdr_des.compute.cards import model_card
from gocfdr_des.dists import Fixed
from gocfdr_des.errors import ScenarioError
from gocfdr_des.frameworks import prompts
from gocfdr_des.frameworks.plan import FrameworkPlan, RecoveryPlan
from gocfdr_des.frameworks.serving import CallCost, EdgeServing, InferenceCall
from gocfdr_des.offloading.algorithm1 import OffloadPolicy
from gocfdr_des.offloading.scheme_costs import CostedStep, DetectionModel
from gocfdr_des.offloading.thresholds import offloading_thresholds
from gocfdr_des.scenario.base import cost_distribution, cost_mean_s
from gocfdr_des.scenario.fdr_schema import BaselineConfig, FdrConfig
from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.vocabulary import UPLINK_STAGE, Step


def _fdr(spec: ScenarioSpec) -> FdrConfig:
    if spec.fdr is None:
        raise ScenarioError("the scenario has no 'fdr' section", path="fdr")
    return spec.fdr


def _ue_stage(spec: ScenarioSpec, stage: str, framework: str) -> CostedStep:
    device = spec.hardware.ue
    if stage not in device.stages_s:
        raise ScenarioError(
            f"framework {framework!r} needs stage {stage!r} on the UE, but profile "
            f"'{device.name}' has {sorted(device.stages_s)}",
            path="hardware.ue.stages",
        )
    cost = device.stages_s[stage]
    return CostedStep(Step(stage, "ue"), cost_mean_s(cost), None, None, cost_distribution(cost))


def _uplink(model: DetectionModel, size: int, representation: str, when: str) -> CostedStep:
    step = Step(UPLINK_STAGE, "uplink", when, payload=representation)  # type: ignore[arg-type]
    return CostedStep(
        step, model.uplink.transfer_time_s(size, model.bandwidth_hz), size, representation
    )


def _inference_step(stage: str, cost, when: str = "always") -> CostedStep:
    step = Step(stage, "edge", when)  # type: ignore[arg-type]
    return CostedStep(step, cost.mean_s, None, None, Fixed(cost.mean_s), gpus=cost.gpus, call=cost)


def _check_models(section: str, **models: str | None) -> list[str]:
    """The section's model names, each checked against the cards with its YAML path."""
    for key, name in models.items():
        if name is not None:
            model_card(name, path=f"fdr.{section}.{key}")
    return [name for name in models.values() if name is not None]


def _bytes(text: str) -> int:
    return len(text.encode("utf-8"))


def _goc_scheme(spec: ScenarioSpec, level: str) -> str:
    choice = _fdr(spec).goc.offloading
    if choice != "auto":
        return choice
    policy = OffloadPolicy.from_thresholds(offloading_thresholds(spec))
    decision = policy.choose(spec.channel.uplink.bandwidth_hz)
    return decision.task_level_scheme if level == "task" else decision.motion_level_scheme


def goc_plan(spec: ScenarioSpec) -> FrameworkPlan:
    fdr = _fdr(spec)
    cfg, task, level = fdr.goc, fdr.task_config, fdr.level
    detection = DetectionModel(spec)
    notes: list[str] = []
    scheme, steps, sg_text = _goc_detection(spec, detection, notes)
    serving = EdgeServing(
        fdr,
        _check_models(
            "goc", task_model=cfg.task_model, motion_model=cfg.motion_model, teacher=cfg.teacher
        ),
        (spec.camera.width_px, spec.camera.height_px),
    )
    rounds, output, verify = _goc_rounds(fdr, serving, sg_text)
    teacher = None
    if cfg.teacher:
        teacher = serving.cost(
            InferenceCall("teacher", cfg.teacher, rounds[0].call.prompt, rounds[0].call.output)
        )
    recovery = RecoveryPlan(
        rounds=rounds,
        verify=verify,
        verification_s=cfg.dt_verification_s,
        round_success_probability=cfg.round_success_probability,
        verified_success_probability=cfg.attempt_success_probability.of(level, fdr.fault),
        unverified_success_probability=(
            cfg.attempt_success_probability.of(level, fdr.fault)
            if level == "task"
            else cfg.round_success_probability
        ),
        teacher=teacher,
        invalid_output_probability=cfg.invalid_output() if level == "task" else 0.0,
        command_bytes=_bytes(output),
        execution=cost_distribution(fdr.execution_cost()),
    )
    probability, source, false_alarm = _goc_detection_errors(fdr)
    return FrameworkPlan(
        framework="goc",
        level=level,
        detection_steps=tuple(steps),
        check_period_s=1.0 / spec.camera.fps_hz,
        detection_probability=probability,
        recovery=recovery,
        stop_bytes=_bytes(fdr.commands.stop_text),
        per_motion=None,
        motion_period_s=task.motion_duration_s,
        scheme=scheme,
        serving=serving,
        notes=tuple(notes),
        detection_source=source,
        false_alarm_probability=false_alarm,
    )


def _goc_detection(
    spec: ScenarioSpec, detection: DetectionModel, notes: list[str]
) -> tuple[str, list, str]:
    """GoC's detection scheme, its costed steps and the scene graph's text (Sec. IV-C;
    the 2D-SG ablation, or the full point cloud without edge points)."""
    fdr = _fdr(spec)
    cfg, task, level = fdr.goc, fdr.task_config, fdr.level
    if cfg.scene_graph == "2d":
        scheme = "local_2d"
        triplets = prompts.image_plane_triplets(task.triplets)
        sg_text = prompts.triplet_text(triplets)
        steps = [
            _ue_stage(spec, "sg2d_extraction", "goc (2D-SG)"),
            _uplink(detection, _bytes(sg_text), "scene_graph_2d", "on_fault"),
        ]
        notes.append("2D-SG: Faster R-CNN on the RGB image, image-plane relations")
    else:
        scheme = _goc_scheme(spec, level)
        steps = list(detection.costed_steps(scheme))
        if level == "task" and scheme == "local_motion":
            scheme = "local_task"
            steps = list(detection.costed_steps(scheme))
        if not cfg.edge_points and scheme == "local_motion":
            cloud = detection.payloads.point_cloud
            if cloud is None:
                raise ScenarioError(
                    "goc.edge_points: false uplinks the full point cloud, so "
                    "representations.point_cloud must be given",
                    path="fdr.goc.edge_points",
                )
            steps = [s for s in steps if s.step.when == "always"]
            steps.append(_uplink(detection, cloud, "point_cloud", "on_fault"))
            notes.append("no edge-point extraction: the full point cloud is uplinked")
        if level == "task":
            steps = [s for s in steps if s.step.stage != "edge_point_extraction"]
        sg_text = prompts.triplet_text(task.triplets)
    return scheme, steps, sg_text


def _goc_rounds(fdr: Any, serving: EdgeServing, sg_text: str) -> tuple[tuple, str, bool]:
    """GoC's recovery rounds (a task-level call; motion-level calls re-prompted with the
    twin's feedback), the command text and whether the twin verifies."""
    cfg, task, level = fdr.goc, fdr.task_config, fdr.level
    if level == "task":
        output = prompts.task_recovery_output(task, task.recovery_actions[fdr.fault])
        call = InferenceCall(
            "recovery",
            cfg.task_model,
            prompts.task_recovery_prompt(task, sg_text, fdr.fault),
            output,
        )
        rounds = (serving.cost(call),)
        verify = False
    else:
        observation = prompts.edge_points_text(task, cfg.prompt_points_per_object)
        output = prompts.motion_recovery_output(task, cfg.waypoints)
        verify = cfg.digital_twin
        count = cfg.max_rounds if verify else 1
        feedback: list[str] = []
        costs = []
        for _ in range(count):
            prompt = prompts.motion_recovery_prompt(task, observation, fdr.fault, feedback)
            costs.append(serving.cost(InferenceCall("recovery", cfg.motion_model, prompt, output)))
            feedback.append(prompts.twin_feedback(output))
        rounds = tuple(costs)
    return rounds, output, verify


def _goc_detection_errors(fdr: Any) -> tuple[float, str, float]:
    """GoC's per-check detection probability, its source and the false-alarm probability:
    assumed, or measured by the 3D-SG network's held-out counts (``fdr.detection``)."""
    cfg, level = fdr.goc, fdr.level
    probability, source, false_alarm = cfg.detection_probability.of(level, fdr.fault), "", 0.0
    measured = fdr.measured_detection() if cfg.scene_graph == "3d" else None
    if measured is not None:  # the 3D-SG network's held-out counts (fdr.detection)
        probability, source, false_alarm = (
            measured.detection,
            measured.source,
            measured.false_alarm,
        )
    return probability, source, false_alarm


def _baseline_recovery(
    spec: ScenarioSpec,
    cfg: BaselineConfig,
    serving: EdgeServing,
    observation: str,
    constraints: str,
    images: int,
) -> RecoveryPlan:
    fdr = _fdr(spec)
    task, level = fdr.task_config, fdr.level
    output = prompts.task_recovery_output(task, cfg.replan_actions)
    prompt = prompts.replan_prompt(task, observation, prompts.FAULT_WORDS[fdr.fault], constraints)
    cost = serving.cost(InferenceCall("replan", cfg.planner, prompt, output, images))
    p = cfg.attempt_success_probability.of(level, fdr.fault)
    return RecoveryPlan(
        rounds=(cost,),
        verify=False,
        verification_s=0.0,
        round_success_probability=1.0,
        verified_success_probability=p,
        unverified_success_probability=p,
        teacher=None,
        invalid_output_probability=0.0,
        command_bytes=_bytes(output),
        execution=cost_distribution(fdr.execution_cost()),
    )


def _baseline_plan(
    spec: ScenarioSpec,
    framework: str,
    cfg: BaselineConfig,
    steps: list[CostedStep],
    recovery: RecoveryPlan,
    per_motion: CallCost,
    serving: EdgeServing,
    check: CallCost | None = None,
) -> FrameworkPlan:
    fdr = _fdr(spec)
    return FrameworkPlan(
        framework=framework,
        level=fdr.level,
        detection_steps=tuple(steps),
        check_period_s=1.0 / cfg.check_rate_hz,
        detection_probability=cfg.detection_probability.of(fdr.level, fdr.fault),
        recovery=recovery,
        stop_bytes=_bytes(fdr.commands.stop_text),
        per_motion=per_motion,
        motion_period_s=fdr.task_config.motion_duration_s,
        scheme=None,
        serving=serving,
        check=check,
    )


def textual_plan(spec: ScenarioSpec) -> FrameworkPlan:
    fdr = _fdr(spec)
    cfg, task = fdr.textual_constraint, fdr.task_config
    detection = DetectionModel(spec)
    serving = EdgeServing(
        fdr,
        _check_models("textual_constraint", checker=cfg.checker, planner=cfg.planner),
        (spec.camera.width_px, spec.camera.height_px),
    )
    motion = "pick the next object and move it to its target"
    constraints = prompts.textual_constraints_output(task, cfg.constraints_per_motion)
    per_motion = serving.cost(
        InferenceCall(
            "constraints", cfg.planner, prompts.constraints_prompt(task, motion), constraints
        )
    )
    check = serving.cost(
        InferenceCall(
            "check",
            cfg.checker,
            prompts.check_prompt(constraints),
            prompts.check_output(),
            images=1,
        )
    )
    steps, rgb_bytes = _textual_image(spec, cfg)
    steps.append(_uplink(detection, rgb_bytes, f"rgb_{cfg.image_format}", "always"))
    steps.append(_inference_step("vlm_check", check))
    recovery = _baseline_recovery(spec, cfg, serving, "<image>", constraints, images=1)
    return _baseline_plan(
        spec, "textual_constraint", cfg, steps, recovery, per_motion, serving, check
    )


def _textual_image(spec: ScenarioSpec, cfg: Any) -> tuple[list[CostedStep], int]:
    """The textual baseline's image: its UE encoding step (if JPEG) and its bytes. Raw: the
    camera's RGB; JPEG by ratio: the raw bytes over ``jpeg_compression_ratio`` and the
    profile's ``jpeg_encoding`` stage; JPEG measured: ``gocfdr profile``'s bytes and mean
    ``cv2.imencode`` time of the rendered frames (:mod:`gocfdr_des.perception.jpeg`)."""
    rgb_bytes = spec.camera.width_px * spec.camera.height_px * spec.camera.rgb_bytes_per_px
    if cfg.image_format != "jpeg":
        return [], rgb_bytes
    if cfg.jpeg_from == "ratio":
        step = _ue_stage(spec, "jpeg_encoding", "textual_constraint")
        return [step], round(rgb_bytes / cfg.jpeg_compression_ratio)
    measured = spec.representations.measured
    if measured is None or measured.rgb_jpeg_bytes is None or measured.rgb_jpeg_encode_s is None:
        raise ScenarioError(
            "jpeg_from: measured needs representations.from_profile naming a gocfdr profile "
            "whose representations.json has rgb_jpeg (bytes and encode_s_mean)",
            path="fdr.textual_constraint.jpeg_from",
        )
    encode_s = measured.rgb_jpeg_encode_s
    step = CostedStep(Step("jpeg_encoding", "ue"), encode_s, None, None, Fixed(encode_s))
    return [step], measured.rgb_jpeg_bytes


def spatial_plan(spec: ScenarioSpec) -> FrameworkPlan:
    fdr = _fdr(spec)
    cfg, task = fdr.spatial_constraint, fdr.task_config
    detection = DetectionModel(spec)
    serving = EdgeServing(
        fdr,
        _check_models("spatial_constraint", checker=cfg.checker, planner=cfg.planner),
        (spec.camera.width_px, spec.camera.height_px),
    )
    keypoints = prompts.keypoints_text(task)
    functions = prompts.constraint_functions_output(task, cfg.constraints_per_motion)
    motion = "pick the next object and move it to its target"
    per_motion = serving.cost(
        InferenceCall(
            "constraints",
            cfg.checker,
            prompts.constraints_prompt(task, motion) + "\n### Keypoints\n" + keypoints,
            functions,
            images=1,
        )
    )
    steps = [
        _ue_stage(spec, "keypoint_extraction", "spatial_constraint"),
        _uplink(detection, len(task.objects) * cfg.keypoint_bytes, "keypoints", "always"),
        CostedStep(
            Step("constraint_evaluation", "edge_cpu"),
            cfg.constraint_evaluation_s,
            None,
            None,
            Fixed(cfg.constraint_evaluation_s),
        ),
    ]
    recovery = _baseline_recovery(spec, cfg, serving, keypoints, functions, images=0)
    return _baseline_plan(spec, "spatial_constraint", cfg, steps, recovery, per_motion, serving)
