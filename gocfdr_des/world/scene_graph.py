"""3D scene graph computed from the physics state (paper Sec. III-C and IV-A).

Stands in for the paper's perception pipeline (segmentation, back-projection, TripletGCN):
nodes and undirected relations are computed geometrically from MuJoCo contacts, world-frame
axis-aligned bounding boxes (AABBs) and distances, optionally corrupted by a per-relation
false-positive / false-negative model (:class:`PerceptionNoise`).

Nodes: the objects, one node per robot (its gripper and moving links: every collision geom
of the arm except base and shoulder), the fixtures (table, containers, bin, pallet) and the
human (body and hand). Pairs considered: object-anything, robot-robot, robot-human and
human-fixture; fixture-fixture and robot-fixture pairs carry no task information and get no
edge. A pair whose geoms' AABB gap exceeds its distance threshold (:data:`NEAR_DISTANCE_M`,
:data:`HUMAN_NEAR_DISTANCE_M` for pairs with the human) gets no edge (paper Sec. IV-A).
Otherwise the pair gets the first relation that holds, in this order:

``grasped by``   object-robot: both finger pads of the robot touch the object;
``inside``       object-container: the object's AABB centre lies within the container's
                 AABB in x and y, and its bottom lies less than :data:`INSIDE_FLOOR_BAND_M`
                 above the container's bottom (it rests on the floor, not on a wall);
``standing on``  object-(object or support): they touch (or their AABB gap is below
                 :data:`CONTACT_GAP_M`), the object's bottom is within
                 :data:`STAND_TOL_M` of the other's top, and its AABB centre lies above the
                 other's AABB in x and y;
``touching``     any contact between the two;
``next to``      none of the above (the gap is below the threshold).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from gocfdr_des.world.geometry import (
    aabb_pair_gaps_m,
    body_collision_geoms,
    contact_geom_pairs,
    geom_aabbs_m,
)
from gocfdr_des.world.scenes import HUMAN_BODY, HUMAN_HAND_BODY
from gocfdr_des.world.triplets import RELATIONS, Triplet, caption_of
from gocfdr_des.world.world import World

__all__ = [
    "HUMAN_NEAR_DISTANCE_M",
    "NEAR_DISTANCE_M",
    "STAND_TOL_M",
    "Node",
    "PerceptionNoise",
    "SceneGraph",
    "SceneGraphBuilder",
]

NEAR_DISTANCE_M = 0.08
"""Edge threshold: pairs farther apart (AABB gap) get no edge."""
HUMAN_NEAR_DISTANCE_M = 0.30
"""Edge threshold for pairs with the human (a safety distance)."""
STAND_TOL_M = 0.01
"""``standing on``: bottom of the upper within this of the top of the lower."""
CONTACT_GAP_M = 0.002
"""``standing on`` also holds without a contact when the AABB gap is below this."""
INSIDE_FLOOR_BAND_M = 0.03
"""``inside``: the object's bottom lies at most this far above the container's bottom."""

NodeKind = Literal["object", "robot", "container", "support", "human"]
_CONTAINER_PREFIXES = ("bin",)
_CONTAINER_SUFFIXES = ("_container",)
_EXCLUDED_ROBOT_LINKS = ("base", "shoulder_link")


@dataclass(frozen=True)
class Node:
    """One scene-graph node: name (body or robot), caption, kind and its collision geoms."""

    name: str
    caption: str
    kind: NodeKind
    geoms: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class SceneGraph:
    """An undirected scene graph at time ``time_s``: nodes and relation triplets."""

    time_s: float
    nodes: tuple[Node, ...]
    triplets: tuple[Triplet, ...]

    def to_text(self) -> str:
        """One ``(subject, relation, object)`` per line, sorted (the uplink payload)."""
        return "\n".join(t.text() for t in self.triplets)

    @property
    def payload_bytes(self) -> int:
        """UTF-8 byte length of :meth:`to_text` (paper Sec. III-D's Psi for a 3D-SG)."""
        return len(self.to_text().encode("utf-8"))

    def has(self, triplet: Triplet) -> bool:
        """Whether an (order-insensitive) match of ``triplet`` is in the graph."""
        return any(triplet.matches(t) for t in self.triplets)

    def relations_of(self, caption: str) -> list[Triplet]:
        """Triplets that involve the node captioned ``caption``."""
        return [t for t in self.triplets if caption in (t.subject, t.object)]


@dataclass(frozen=True)
class PerceptionNoise:
    """Per-relation false-positive / false-negative rates of the perceived scene graph.

    A true triplet is dropped with probability ``false_negative[relation]``; for every
    considered node pair within its distance threshold, each relation it does not have is
    added with probability ``false_positive[relation]``. Missing relations have rate 0.
    """

    false_positive: dict[str, float] = field(default_factory=dict)
    false_negative: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, rates in (
            ("false_positive", self.false_positive),
            ("false_negative", self.false_negative),
        ):
            for relation, rate in rates.items():
                if relation not in RELATIONS:
                    raise ValueError(
                        f"{name} rate given for unknown relation {relation!r}; "
                        f"relations: {', '.join(RELATIONS)}"
                    )
                if not 0.0 <= rate <= 1.0:
                    raise ValueError(f"{name} rate {rate} of {relation!r} is not in [0, 1]")


class SceneGraphBuilder:
    """Computes :class:`SceneGraph` s of one world (node geometry is indexed once).

    Args:
        world: The world to observe.
        noise: Optional perception noise; then ``rng`` must be given.
        rng: Generator for the noise draws.
    """

    def __init__(
        self,
        world: World,
        noise: PerceptionNoise | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        if noise is not None and rng is None:
            raise ValueError("PerceptionNoise needs a numpy Generator (rng) for its draws")
        self.world = world
        self.noise = noise
        self.rng = rng
        self.nodes = tuple(self._make_nodes())
        model = world.model
        self._geoms = np.concatenate([n.geoms for n in self.nodes])
        self._local_aabbs = model.geom_aabb[self._geoms]  # the model's: fixed
        self._geom_node = np.full(model.ngeom, -1)
        for i, node in enumerate(self.nodes):
            self._geom_node[node.geoms] = i
        # slices of self._geoms per node
        sizes = [len(n.geoms) for n in self.nodes]
        self._starts = np.concatenate(([0], np.cumsum(sizes)[:-1]))
        self._pairs = self._considered_pairs()
        # the pairs' distance limits, for one vectorised gap test
        self._pair_limit_m = np.array(
            [
                HUMAN_NEAR_DISTANCE_M
                if "human" in (self.nodes[i].kind, self.nodes[j].kind)
                else NEAR_DISTANCE_M
                for i, j in self._pairs
            ]
        )
        # the geom pairs of the considered node pairs, node pair by node pair: the gap of a
        # node pair is the least gap of its geom pairs (MuJoCo's AABBs, see compute)
        ranges = [range(s, s + n) for s, n in zip(self._starts.tolist(), sizes, strict=True)]
        geom_pairs = [(a, b) for i, j in self._pairs for a in ranges[i] for b in ranges[j]]
        geom_index = np.array(geom_pairs, dtype=int).reshape(-1, 2)
        self._gap_first = np.ascontiguousarray(geom_index[:, 0])
        self._gap_second = np.ascontiguousarray(geom_index[:, 1])
        counts = [len(ranges[i]) * len(ranges[j]) for i, j in self._pairs]
        self._gap_starts = np.concatenate(([0], np.cumsum(counts)[:-1])).astype(int)
        self._pads = {
            i: (world.robots[n.name].left_pad_geoms, world.robots[n.name].right_pad_geoms)
            for i, n in enumerate(self.nodes)
            if n.kind == "robot"
        }

    def _make_nodes(self) -> list[Node]:
        world, layout, model = self.world, self.world.layout, self.world.model
        nodes = [
            Node(o, caption_of(o, layout), "object", self._body_geoms([o])) for o in layout.objects
        ]
        for robot, handles in world.robots.items():
            excluded = {world.body_id(f"{robot}/{link}") for link in _EXCLUDED_ROBOT_LINKS}
            bodies = [b for b in handles.body_ids if b not in excluded]
            nodes.append(
                Node(robot, caption_of(robot, layout), "robot", body_collision_geoms(model, bodies))
            )
        for fixture in layout.fixtures:
            kind: NodeKind = (
                "container"
                if fixture.startswith(_CONTAINER_PREFIXES) or fixture.endswith(_CONTAINER_SUFFIXES)
                else "support"
            )
            nodes.append(
                Node(fixture, caption_of(fixture, layout), kind, self._body_geoms([fixture]))
            )
        nodes.append(
            Node(HUMAN_BODY, "human", "human", self._body_geoms([HUMAN_BODY, HUMAN_HAND_BODY]))
        )
        return nodes

    def _body_geoms(self, bodies: list[str]) -> np.ndarray:
        return body_collision_geoms(self.world.model, [self.world.body_id(b) for b in bodies])

    def _considered_pairs(self) -> list[tuple[int, int]]:
        pairs = []
        fixed = ("container", "support")
        for i, a in enumerate(self.nodes):
            for j in range(i + 1, len(self.nodes)):
                b = self.nodes[j]
                kinds = {a.kind, b.kind}
                if a.kind in fixed and b.kind in fixed:
                    continue
                if "robot" in kinds and kinds & set(fixed):
                    continue
                pairs.append((i, j))
        return pairs

    @property
    def pairs(self) -> tuple[tuple[int, int], ...]:
        """The node pairs (indices into :attr:`nodes`) that can carry a relation."""
        return tuple(self._pairs)

    def node(self, name: str) -> Node:
        """The node of body or robot ``name``."""
        for n in self.nodes:
            if n.name == name:
                return n
        raise ValueError(f"No scene-graph node named {name!r}")

    # ----------------------------------------------------------------- compute
    def compute(self) -> SceneGraph:
        """The scene graph of the world's current state."""
        model, data = self.world.model, self.world.data
        centres, halves = geom_aabbs_m(model, data, self._geoms, self._local_aabbs)
        # least gap over the geom pairs of each considered node pair
        pair_gap = np.minimum.reduceat(
            aabb_pair_gaps_m(centres, halves, self._gap_first, self._gap_second),
            self._gap_starts,
        )
        lo_g, hi_g = centres - halves, centres + halves
        # per-node boxes as nested lists of floats: the predicates below compare scalars
        lo = np.minimum.reduceat(lo_g, self._starts, axis=0).tolist()
        hi = np.maximum.reduceat(hi_g, self._starts, axis=0).tolist()

        contacts = contact_geom_pairs(data)
        node_pairs = self._geom_node[contacts] if len(contacts) else np.zeros((0, 2), int)
        touching = {
            (min(a, b), max(a, b)) for a, b in node_pairs.tolist() if a >= 0 and b >= 0 and a != b
        }
        contact_geoms = {(int(g1), int(g2)) for g1, g2 in contacts.tolist()}

        triplets: list[Triplet] = []
        near_pairs: list[tuple[int, int, str | None]] = []
        near = np.nonzero(~(pair_gap > self._pair_limit_m))[0].tolist()  # in pair order
        for k in near:
            i, j = self._pairs[k]
            touch = (i, j) in touching
            close = touch or pair_gap[k] <= CONTACT_GAP_M
            triplet = self._relation(i, j, lo, hi, touch, close, contact_geoms)
            near_pairs.append((i, j, triplet.relation))
            triplets.append(triplet)
        if self.noise is not None:
            triplets = self._perturb(triplets, near_pairs)
        triplets.sort()
        return SceneGraph(self.world.time_s, self.nodes, tuple(triplets))

    def _relation(
        self,
        i: int,
        j: int,
        lo: list[list[float]],
        hi: list[list[float]],
        touch: bool,
        close: bool,
        contact_geoms: set[tuple[int, int]],
    ) -> Triplet:
        a, b = self.nodes[i], self.nodes[j]
        # orient: object first; robot before human
        if b.kind == "object" and a.kind != "object":
            i, j, a, b = j, i, b, a
        if a.kind == "object" and b.kind == "robot" and self._pads_touch(j, a.geoms, contact_geoms):
            return Triplet(a.caption, "grasped by", b.caption)
        if a.kind == "object" and b.kind == "container" and _inside(lo[i], hi[i], lo[j], hi[j]):
            return Triplet(a.caption, "inside", b.caption)
        if a.kind == "object" and b.kind in ("object", "support") and close:
            for up, down in ((i, j), (j, i)):
                if _stands_on(lo[up], hi[up], lo[down], hi[down]):
                    return Triplet(self.nodes[up].caption, "standing on", self.nodes[down].caption)
        relation = "touching" if touch else "next to"
        return Triplet(a.caption, relation, b.caption)

    def _pads_touch(
        self, robot: int, obj_geoms: np.ndarray, contacts: set[tuple[int, int]]
    ) -> bool:
        left, right = self._pads[robot]
        obj = set(obj_geoms.tolist())

        def touches(pads: np.ndarray) -> bool:
            return any((p, g) in contacts or (g, p) in contacts for p in pads.tolist() for g in obj)

        return touches(left) and touches(right)

    def _perturb(
        self, triplets: list[Triplet], near_pairs: list[tuple[int, int, str | None]]
    ) -> list[Triplet]:
        assert self.noise is not None and self.rng is not None  # checked in __init__
        fn, fp = self.noise.false_negative, self.noise.false_positive
        kept = [t for t in triplets if self.rng.random() >= fn.get(t.relation, 0.0)]
        for i, j, true_relation in near_pairs:
            for relation in RELATIONS:
                rate = fp.get(relation, 0.0)
                if relation != true_relation and rate > 0.0 and self.rng.random() < rate:
                    kept.append(Triplet(self.nodes[i].caption, relation, self.nodes[j].caption))
        return kept


def _centre_within_xy(
    lo: list[float], hi: list[float], s_lo: list[float], s_hi: list[float]
) -> bool:
    """The box (lo, hi)'s centre lies within the other box's x and y extent."""
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    return s_lo[0] <= cx <= s_hi[0] and s_lo[1] <= cy <= s_hi[1]


def _inside(lo: list[float], hi: list[float], c_lo: list[float], c_hi: list[float]) -> bool:
    in_xy = _centre_within_xy(lo, hi, c_lo, c_hi)
    return in_xy and c_lo[2] - STAND_TOL_M <= lo[2] <= c_lo[2] + INSIDE_FLOOR_BAND_M


def _stands_on(lo: list[float], hi: list[float], s_lo: list[float], s_hi: list[float]) -> bool:
    above = _centre_within_xy(lo, hi, s_lo, s_hi)
    return above and abs(lo[2] - s_hi[2]) <= STAND_TOL_M
