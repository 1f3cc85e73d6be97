"""Task-level recovery planned on a framework's own representation (paper Sec. III-B, V-B).

:class:`RepresentationReplanner` is the baselines' LLM stand-in under
``cosim.recovery_information: representation``: the observation its framework uplinks is
turned into a scene estimate (:func:`~gocfdr_des.cosim.planners.observations.framework_estimate`)
and the same symbolic logic as :class:`~gocfdr_des.cosim.planners.symbolic.SymbolicReplanner`
plans on it (:func:`~gocfdr_des.cosim.planners.symbolic.plan_on_estimate`). For GoC the
estimate is the physics state, so its command is exactly the symbolic replanner's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from gocfdr_des.cosim.planners.context import RecoveryContext
from gocfdr_des.cosim.planners.estimate import SceneEstimate
from gocfdr_des.cosim.planners.observations import framework_estimate
from gocfdr_des.cosim.planners.symbolic import SymbolicReplanner
from gocfdr_des.scenario.fdr_schema import TaskConfig
from gocfdr_des.world.world import World

__all__ = ["RepresentationReplanner"]


@dataclass(frozen=True)
class RepresentationReplanner(SymbolicReplanner):
    """Symbolic task-level recovery on what ``framework``'s representation carries.

    Attributes:
        framework: A registered framework's name (``fdr.framework``).
        task: The task as the frameworks' prompts describe it (the keypoint prompt is
            built from it, as the registered framework's ``observe`` does).
        describe: The scene description of the current state, for a framework whose
            observation is text (:mod:`~gocfdr_des.cosim.frame_description`); None for
            the others.
    """

    framework: str
    task: TaskConfig
    describe: Callable[[], str] | None = None

    def estimate(self, world: World, context: RecoveryContext) -> SceneEstimate:
        """The scene estimate rebuilt from the framework's observation alone."""
        description = None if self.describe is None else self.describe()
        return framework_estimate(self.framework, world, context, self.task, description)
