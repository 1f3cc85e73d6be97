"""The textual baseline's scene description: the text a vision-language model would write of
a frame, and its parser (paper Sec. III-B, V-B).

In the paper the textual baseline's constraints and replanning come from a VLM that looks
at the image. Its text carries what such a description carries: each object's name, a
coarse position and its relations to what it stands on, sits inside or is held by; never
an extent, a yaw or an exact coordinate. One line per object::

    red workpiece: at x 40 cm, y -10 cm; standing on table
    cup: at x 20 cm, y 30 cm; inside bin
    banana: not visible

The position is the object's horizontal position on the table plane (world x, y) rounded
to the description's resolution (``cosim.text_description.position_resolution``: a person
or a VLM says "about 40 cm", not "38.7 cm"). Heights are not described: a planner infers
them from the support relation (:mod:`.observations`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from gocfdr_des.vocabulary import Relation

__all__ = [
    "DESCRIBED_RELATIONS",
    "ObjectDescription",
    "description_text",
    "parse_description",
    "rounded_m",
]

DESCRIBED_RELATIONS: tuple[Relation, ...] = ("grasped by", "inside", "standing on")
"""The relations a description states (support and grasp; proximity is left out, as a
caption of the scene leaves it out)."""

_LINE = re.compile(r"^(?P<caption>[^:]+): (?P<rest>.+)$")
_POSITION = re.compile(r"^at x (?P<x>-?\d+) cm, y (?P<y>-?\d+) cm$")
_NOT_VISIBLE = "not visible"


@dataclass(frozen=True)
class ObjectDescription:
    """One object as the description states it.

    Attributes:
        caption: The object's caption (its name in the text).
        xy_m: Its rounded horizontal position in metres; None when it is not visible.
        relations: ``(relation, other caption)`` pairs it is in, in the text's order.
    """

    caption: str
    xy_m: tuple[float, float] | None
    relations: tuple[tuple[str, str], ...] = ()

    def related(self, relation: str, other: str) -> bool:
        """Whether the description says ``caption relation other``."""
        return (relation, other) in self.relations


def rounded_m(value_m: float, resolution_m: float) -> float:
    """``value_m`` rounded to the nearest multiple of ``resolution_m`` (> 0), half away
    from zero (as a description rounds), in whole centimetres."""
    if not resolution_m > 0:
        raise ValueError(f"Description resolution {resolution_m!r} m must be > 0")
    # the quotient to 1e-9 first: 0.15 / 0.10 is 1.4999... in binary, a half for a reader
    steps = math.floor(round(abs(value_m) / resolution_m, 9) + 0.5)
    return math.copysign(round(steps * resolution_m * 100) / 100, value_m) if steps else 0.0


def description_text(objects: Iterable[ObjectDescription], resolution_m: float) -> str:
    """The description, one line per object, positions rounded to ``resolution_m``."""
    lines = []
    for obj in objects:
        if obj.xy_m is None:
            lines.append(f"{obj.caption}: {_NOT_VISIBLE}")
            continue
        x_cm, y_cm = (round(rounded_m(v, resolution_m) * 100) for v in obj.xy_m)
        parts = [f"at x {x_cm} cm, y {y_cm} cm"]
        parts += [f"{relation} {other}" for relation, other in obj.relations]
        lines.append(f"{obj.caption}: " + "; ".join(parts))
    return "\n".join(lines)


def _relation_of(part: str) -> tuple[str, str]:
    for relation in DESCRIBED_RELATIONS:
        if part.startswith(relation + " "):
            return relation, part[len(relation) + 1 :]
    raise ValueError(f"Not a described relation: {part!r}")


def parse_description(text: str) -> Mapping[str, ObjectDescription]:
    """Caption -> :class:`ObjectDescription` of :func:`description_text`'s text."""
    described: dict[str, ObjectDescription] = {}
    for line in text.splitlines():
        match = _LINE.match(line.strip())
        if match is None:
            raise ValueError(f"Not a description line: {line[:80]!r}")
        caption, rest = match["caption"], match["rest"]
        if rest == _NOT_VISIBLE:
            described[caption] = ObjectDescription(caption, None)
            continue
        head, *parts = rest.split("; ")
        position = _POSITION.match(head)
        if position is None:
            raise ValueError(f"Not a described position: {head[:80]!r}")
        xy_m = (int(position["x"]) / 100, int(position["y"]) / 100)
        described[caption] = ObjectDescription(caption, xy_m, tuple(_relation_of(p) for p in parts))
    return described
