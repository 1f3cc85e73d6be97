"""The observations a recovery prompt can carry: one student, each framework's representation.

The dataset records, at every recovery round, the prompt each framework would send with
its own observation of the same physics state, and the same teacher answer. Training and
evaluating one student the same way on each representation measures what that
representation lets a model do (the information content the paper credits for the success
gaps of Sec. V-C and the 2D-SG ablation of Sec. V-E). The paper's baselines used a 90B
model on these inputs; here the learner is SmolLM2-135M for every row kind.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DEFAULT_REPRESENTATION", "REPRESENTATIONS", "SCENE_GRAPH_2D", "Representation"]

SCENE_GRAPH_2D = "goc_2d_sg"
"""The row kind of GoC's task-level prompt with the 2D scene graph in place of the 3D-SG."""


@dataclass(frozen=True)
class Representation:
    """A representation's dataset rows (their ``framework`` field) and what it carries."""

    rows: str
    carries: str


REPRESENTATIONS: dict[str, Representation] = {
    "3d_sg": Representation(
        "goc", "GoC: the 3D scene graph's triplets computed on the physics state"
    ),
    "keypoints": Representation(
        "spatial_constraint",
        "spatial-constraint baseline: one keypoint per body (its box centre, m) and the "
        "constraint functions",
    ),
    "textual": Representation(
        "textual_constraint",
        "textual baseline: the textual constraints and the violated one; the image stays a "
        "placeholder (no geometry)",
    ),
    "2d_sg": Representation(
        SCENE_GRAPH_2D,
        "2D scene graph: image-plane relations (left of, right of, above, below, overlapping) "
        "of the camera's visible instance boxes, no depth",
    ),
}
"""The ``--representation`` choices of ``gocfdr slm train`` and ``gocfdr slm eval``."""
DEFAULT_REPRESENTATION = "3d_sg"
"""The student's own representation (GoC's)."""
