"""Recovery planners: the interface (:mod:`.context`), task level (:mod:`.symbolic`), motion
level (:mod:`.waypoint`) and the footprint geometry they plan with (:mod:`.footprints`)."""

from gocfdr_des.cosim.planners.context import (
    Proposal,
    RecoveryContext,
    RecoveryPlanner,
    adopt_grasp_state,
    context_at_stop,
    recovery_plan,
)
from gocfdr_des.cosim.planners.symbolic import RecoveryInfeasibleError, SymbolicReplanner
from gocfdr_des.cosim.planners.waypoint import (
    CLEARANCE_STEP_M,
    MAX_CLEARANCE_M,
    MIN_CLEARANCE_M,
    WaypointReplanner,
)

__all__ = [
    "CLEARANCE_STEP_M",
    "MAX_CLEARANCE_M",
    "MIN_CLEARANCE_M",
    "Proposal",
    "RecoveryContext",
    "RecoveryInfeasibleError",
    "RecoveryPlanner",
    "SymbolicReplanner",
    "WaypointReplanner",
    "adopt_grasp_state",
    "context_at_stop",
    "recovery_plan",
]
