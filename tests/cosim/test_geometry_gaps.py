"""Box gaps of the scene graph: closed forms, and the pair list against the full matrix."""

from __future__ import annotations

import numpy as np

from gocfdr_des.world.geometry import aabb_gap_m, aabb_pair_gaps_m
from gocfdr_des.world.scene_graph import SceneGraphBuilder


def test_gap_of_separated_boxes_is_the_corner_distance() -> None:
    centres = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.0], [0.5, 0.0, 0.0]])
    halves = np.full((3, 3), 0.5)
    gaps = aabb_pair_gaps_m(centres, halves, np.array([0, 0, 1]), np.array([1, 2, 2]))
    # box 1 spans x 2.5-3.5, y 3.5-4.5: 2 x 3 from box 0, 1.5 x 3 from box 2 (x 0-1);
    # boxes 0 and 2 overlap: gap 0
    assert np.allclose(gaps, [np.hypot(2.0, 3.0), 0.0, np.hypot(1.5, 3.0)])


def test_pair_gaps_are_the_full_matrix_entries_bit_for_bit() -> None:
    rng = np.random.default_rng(7)
    centres, halves = rng.normal(size=(40, 3)), rng.uniform(0.01, 0.3, size=(40, 3))
    first, second = np.triu_indices(40, k=1)
    full = aabb_gap_m(centres, halves, centres, halves)
    assert (
        full[first, second].tobytes() == aabb_pair_gaps_m(centres, halves, first, second).tobytes()
    )


def test_builder_pairs_cover_every_geom_pair_of_each_considered_node_pair(sorting_world) -> None:
    builder = SceneGraphBuilder(sorting_world)
    bounds = np.append(builder._starts, len(builder._geoms))
    ends = np.append(builder._gap_starts[1:], len(builder._gap_first))
    for (i, j), start, end in zip(builder._pairs, builder._gap_starts, ends, strict=True):
        got = set(zip(builder._gap_first[start:end], builder._gap_second[start:end], strict=True))
        want = {
            (a, b) for a in range(bounds[i], bounds[i + 1]) for b in range(bounds[j], bounds[j + 1])
        }
        assert got == want
