"""Scene-graph triplets and the captions of scene nodes (paper Sec. III-C, IV-A)."""

from __future__ import annotations

from typing import NamedTuple

from gocfdr_des.vocabulary import RELATIONS, Relation
from gocfdr_des.world.scenes import HUMAN_BODY, SceneLayout

__all__ = ["RELATIONS", "Relation", "Triplet", "caption_of"]


class Triplet(NamedTuple):
    """``(subject, relation, object)`` with node captions, e.g. ``(parcel, grasped by, robot)``.

    Relations are undirected (paper Sec. III-C); the subject is written first by convention
    (the item that stands on / is inside / is grasped by the other). :meth:`matches` ignores
    the order.
    """

    subject: str
    relation: str
    object: str

    def matches(self, other: Triplet) -> bool:
        """Same relation between the same unordered pair of nodes."""
        return self.relation == other.relation and {self.subject, self.object} == {
            other.subject,
            other.object,
        }

    def text(self) -> str:
        """``(subject, relation, object)``."""
        return f"({self.subject}, {self.relation}, {self.object})"


def caption_of(name: str, layout: SceneLayout) -> str:
    """Caption of body or robot ``name``: ``red workpiece``, ``left robot``, ``human``.

    A scene's only robot is captioned ``robot``.
    """
    if name in layout.robots:
        return "robot" if len(layout.robots) == 1 else f"{name} robot"
    if name == HUMAN_BODY:
        return "human"
    return name.replace("_", " ")
