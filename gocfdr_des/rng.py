"""Named random streams from one root seed (numpy ``SeedSequence``).

A stream is addressed by a path of names, e.g. ``("rep", 3, "ue", 1, "uplink_fading")``;
each name becomes a 32-bit word of the ``spawn_key`` (strings via BLAKE2b), so streams are
independent, and adding a component, a UE or a sweep point shifts no other stream. Sweep
points deliberately share streams (common random numbers across the sweep): replication
``r`` sees the same fading and fault draws at every bandwidth, which makes differences
between points, and the crossings B1/B2, far less noisy.
"""

from __future__ import annotations

import hashlib

import numpy as np


def _word(name: str | int) -> int:
    if isinstance(name, int) and not isinstance(name, bool):
        if not 0 <= name <= 0xFFFFFFFF:
            raise ValueError(f"stream index {name} must be in [0, 2**32)")
        return name
    digest = hashlib.blake2b(str(name).encode("utf-8"), digest_size=4).digest()
    return int.from_bytes(digest, "little")


def seed_sequence(root_seed: int, *path: str | int) -> np.random.SeedSequence:
    """The ``SeedSequence`` of the stream at ``path`` under ``root_seed``."""
    return np.random.SeedSequence(entropy=root_seed, spawn_key=tuple(_word(p) for p in path))


def stream(root_seed: int, *path: str | int) -> np.random.Generator:
    """A fresh ``numpy.random.Generator`` (PCG64) for the stream at ``path``."""
    return np.random.Generator(np.random.PCG64(seed_sequence(root_seed, *path)))
