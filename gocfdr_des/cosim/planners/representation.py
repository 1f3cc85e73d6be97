"""Task-level recovery planned on a framework's own representation (paper Sec. III-B, V-B).

:class:`RepresentationReplanner` is the baselines' LLM stand-in under
``cosim.recovery_information: representation``: the observation its framework uplinks is
turned into a scene estimate (:func:`~gocfdr_des.cosim.planners.observations.framework_estimate`)
and the same symbolic logic as :class:`~gocfdr_des.cosim.planners.symbolic.SymbolicReplanner`
plans on it (:func:`~gocfdr_des.cosim.planners.symbolic.plan_on_estimate`). For GoC the
estimate is the physics state, so its command is exactly the symbolic replanner's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gocfdr_des.cosim.planners.context import Proposal, RecoveryContext, check_robot
from gocfdr_des.cosim.planners.observations import framework_estimate
from gocfdr_des.cosim.planners.symbolic import plan_on_estimate
from gocfdr_des.scenario.fdr_schema import TaskConfig
from gocfdr_des.world.world import World

__all__ = ["RepresentationReplanner"]


@dataclass(frozen=True)
class RepresentationReplanner:
    """Symbolic task-level recovery on what ``framework``'s representation carries.

    Attributes:
        framework: ``goc``, ``spatial_constraint`` or ``textual_constraint``.
        task: The task as the frameworks' prompts describe it (the keypoint prompt is
            built from it, as :func:`~gocfdr_des.slm.prompts.world_observation` does).
    """

    framework: str
    task: TaskConfig

    def propose(
        self,
        world: World,
        context: RecoveryContext,
        feedback: Sequence[str] = (),
        rng: np.random.Generator | None = None,
    ) -> Proposal:
        """Recovery steps for ``context`` planned on the framework's estimate of ``world``
        (the robot is checked first: the estimate is built around it)."""
        check_robot(world, context.robot)
        estimate = framework_estimate(self.framework, world, context, self.task)
        return plan_on_estimate(world, context, estimate)
