"""Each framework's recovery prompt for a co-simulated fault (paper Sec. III-B, IV-D).

The texts come from the same functions of :mod:`gocfdr_des.frameworks.prompts` that
:mod:`gocfdr_des.frameworks.build` uses for the inference cost of a request; only the
observation is the co-simulation's instead of the scenario's static one: GoC task level
gets the 3D-SG computed on the physics state at the stop, GoC motion level the edge points of
the bodies as they are then (the task-relevant objects and the obstacles the twin sees), the
spatial-constraint baseline one keypoint per object (its centre) and the textual baseline
its image placeholder. :func:`framework_prompt` with the scenario's own observation gives
exactly the prompt of :func:`~gocfdr_des.frameworks.build.framework_plan` (a test checks it).
"""

from __future__ import annotations

from gocfdr_des.cosim.planners.observations import world_task_config
from gocfdr_des.frameworks import prompts
from gocfdr_des.scenario.fdr_schema import FdrConfig, TaskConfig
from gocfdr_des.world.scene_graph import SceneGraphBuilder
from gocfdr_des.world.world import World

__all__ = ["framework_prompt", "world_observation", "world_task_config"]


def world_observation(
    framework: str, level: str, world: World, task: TaskConfig, fdr: FdrConfig
) -> str:
    """What the framework's representation carries of ``world`` now."""
    if framework == "goc":
        if level == "task":
            return SceneGraphBuilder(world).compute().to_text()
        return prompts.edge_points_text(
            world_task_config(world, task), fdr.goc.prompt_points_per_object
        )
    if framework == "spatial_constraint":
        return prompts.keypoints_text(world_task_config(world, task))
    return "<image>"


def framework_prompt(
    framework: str,
    level: str,
    task: TaskConfig,
    fdr: FdrConfig,
    fault: str,
    observation: str,
    feedback: list[str] | tuple[str, ...] = (),
) -> str:
    """The recovery prompt ``framework`` builds (see :mod:`gocfdr_des.frameworks.build`)."""
    if framework == "goc":
        if level == "task":
            return prompts.task_recovery_prompt(task, observation, fault)
        return prompts.motion_recovery_prompt(task, observation, fault, list(feedback))
    if framework == "spatial_constraint":
        cfg = fdr.spatial_constraint
        constraints = prompts.constraint_functions_output(task, cfg.constraints_per_motion)
    else:
        cfg = fdr.textual_constraint
        constraints = prompts.textual_constraints_output(task, cfg.constraints_per_motion)
    return prompts.replan_prompt(task, observation, prompts.FAULT_WORDS[fault], constraints)
