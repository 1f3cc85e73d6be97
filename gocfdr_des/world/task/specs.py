"""The paper's three task specifications (Sec. V-A): scene, grasps and ordered placements."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from gocfdr_des.world.control import GraspSpec

__all__ = ["TASK_NAMES", "Placement", "Relation", "TaskSpec", "task_spec"]

TASK_NAMES: tuple[str, ...] = ("workpiece_sorting", "grocery_packing", "parcel_palletising")

Relation = Literal["inside", "standing on"]
"""How a delivered item relates to its support."""


@dataclass(frozen=True)
class Placement:
    """One item's job: who carries it where, and where it counts as delivered.

    ``slot_xy_m`` is relative to ``target`` body's origin; ``support`` is the body the item
    must end up on (``target`` itself unless stacking), ``relation`` its expected relation.
    """

    obj: str
    robot: str
    target: str
    slot_xy_m: tuple[float, float] = (0.0, 0.0)
    yaw_rad: float = 0.0
    support: str | None = None
    relation: Relation = "inside"

    @property
    def support_body(self) -> str:
        """The body the item ends up on or in: ``support``, else ``target``."""
        return self.support or self.target


@dataclass(frozen=True)
class TaskSpec:
    """A task: scene, grasps per object and ordered placements."""

    name: str
    scene: str
    grasps: dict[str, GraspSpec]
    placements: tuple[Placement, ...]


_TASKS: dict[str, TaskSpec] = {
    "workpiece_sorting": TaskSpec(
        name="workpiece_sorting",
        scene="workpiece_sorting",
        grasps={c: GraspSpec(0.0) for c in ("red_workpiece", "green_workpiece", "blue_workpiece")},
        placements=tuple(
            Placement(f"{c}_workpiece", "arm", f"{c}_container") for c in ("red", "green", "blue")
        ),
    ),
    "grocery_packing": TaskSpec(
        name="grocery_packing",
        scene="grocery_packing",
        grasps={
            "milk_carton": GraspSpec(0.045),
            "banana": GraspSpec(0.004),
            "cup": GraspSpec(0.02),
        },
        placements=(
            Placement("milk_carton", "left", "bin", (-0.09, 0.0)),
            Placement("banana", "right", "bin", (0.0, 0.0), yaw_rad=np.pi / 2),
            Placement("cup", "right", "bin", (0.09, 0.0)),
        ),
    ),
    "parcel_palletising": TaskSpec(
        name="parcel_palletising",
        scene="parcel_palletising",
        grasps={
            "large_parcel": GraspSpec(0.015),
            "medium_parcel": GraspSpec(0.01),
            "small_parcel": GraspSpec(0.0),
        },
        placements=(
            Placement("large_parcel", "left", "pallet", relation="standing on"),
            Placement(
                "medium_parcel", "right", "pallet", support="large_parcel", relation="standing on"
            ),
            Placement(
                "small_parcel", "left", "pallet", support="medium_parcel", relation="standing on"
            ),
        ),
    ),
}


def task_spec(task: str) -> TaskSpec:
    """The spec of ``task``; raises ValueError for an unknown name."""
    if task not in _TASKS:
        raise ValueError(f"Unknown task {task!r}; expected one of {', '.join(TASK_NAMES)}")
    return _TASKS[task]
