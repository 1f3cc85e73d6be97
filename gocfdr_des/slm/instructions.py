"""Instruction templates: the wordings of each task that the recovery prompts are built with.

The prompt builders of :mod:`gocfdr_des.frameworks.prompts` write the task as the scenario's
``tasks.<task>.description`` (template 0 below is that text, from ``scenarios/paper/fdr/
tasks.yaml``). The dataset builds every prompt once per template, with the same builders and
only the description replaced, so that a test split can hold wordings the student never saw
in training: templates :data:`HELD_OUT` are never in a train or validation row. The
paraphrases are this project's (the paper gives one description per task, Sec. V-A); they
keep the task's facts (objects, targets, order rules) and change the words and their order.
"""

from __future__ import annotations

__all__ = ["HELD_OUT", "TEMPLATES", "TRAIN_TEMPLATES", "template_text"]

TEMPLATES: dict[str, tuple[str, ...]] = {
    "workpiece_sorting": (
        "One robot sorts three workpieces (red, green, blue) into the containers of the same "
        "colour on the table.",
        "A single arm puts each of the three workpieces, red, green and blue, into the "
        "container that has its colour.",
        "Sort the red, green and blue workpieces on the table: each goes into the container "
        "of matching colour, using the one robot.",
        "The robot's job is colour sorting: the red workpiece to the red container, the green "
        "one to the green container, the blue one to the blue container.",
        "Using its only robot arm, the cell must place every coloured workpiece (three of "
        "them) inside the same-coloured box on the table.",
        "Three workpieces lie on the table in red, green and blue; one manipulator has to drop "
        "each into the container whose colour it shares.",
    ),
    "grocery_packing": (
        "Two robots pick a milk carton, a banana and a cup of different shapes and heights from "
        "the table and place them into the bin, in any order, with a feasible space allocation.",
        "Two arms pack the groceries on the table (a milk carton, a banana, a cup) into the bin; "
        "any order works as long as everything fits.",
        "Pack the milk carton, the banana and the cup into the bin with the two robots, choosing "
        "any order and a placement that leaves room for all three.",
        "The two robots load three grocery items of different shapes, a cup, a banana and a "
        "milk carton, from the table into the bin so that they all fit.",
        "Both manipulators work together to move every grocery item from the table into the "
        "bin (carton of milk, banana, cup); the order is free, the space must suffice.",
        "Get the cup, the banana and the milk carton off the table and into the bin using the "
        "pair of robot arms, in whatever order gives a feasible arrangement.",
    ),
    "parcel_palletising": (
        "Two robots pick parcels of three sizes from the table and stack them on the pallet in "
        "the predefined order, larger parcels below smaller ones, stably.",
        "Two arms build a stable stack on the pallet from the three parcels on the table: the "
        "largest at the bottom, the smallest on top.",
        "Stack the large, medium and small parcels on the pallet with the two robots, bigger "
        "ones underneath smaller ones, so that the stack stays stable.",
        "The two robots palletise three parcels of different sizes in the fixed order, each "
        "parcel resting on a larger one, and keep the stack steady.",
        "Both manipulators move the three parcels from the table onto the pallet, ordered by "
        "size with the big parcel lowest, forming a stack that does not tip.",
        "Using the pair of robot arms, place the parcels on the pallet from largest to "
        "smallest, one on top of the other, into a stable pile.",
    ),
}
"""Per task, its wordings; index 0 is the scenario's own description."""

HELD_OUT: tuple[int, ...] = (4, 5)
"""Templates only the ``test_unseen`` split holds: never in a train or validation prompt."""
TRAIN_TEMPLATES: tuple[int, ...] = tuple(
    k for k in range(len(TEMPLATES["workpiece_sorting"])) if k not in HELD_OUT
)
"""Templates the train, validation and (seen-wording) test splits draw from."""


def template_text(task: str, template: int) -> str:
    """The wording ``template`` of ``task`` (a KeyError / IndexError names an unknown one)."""
    return TEMPLATES[task][template]
