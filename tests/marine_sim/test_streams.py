"""The world seed's streams and the block-drawn numbers: made directly from a seed's
``SeedSequence`` child, they are the children ``spawn`` gives; ``Normals.pair`` is two
``next`` calls, across a block's end too."""

from __future__ import annotations

import numpy as np

from marine_sim.dynamics.streams import Normals, family_stream, navigation_stream, stream, streams


def test_the_streams_are_the_spawned_children_of_the_seed() -> None:
    for seed in (0, 5, 100000, 2**40 + 3):
        spawned = [np.random.default_rng(c).random(4).tolist()
                   for c in np.random.SeedSequence(seed).spawn(5)]
        made = [g.random(4).tolist() for g in
                (*streams(seed), family_stream(seed), navigation_stream(seed))]
        assert made == spawned
        assert stream(seed, 4).random(4).tolist() == spawned[4]


def test_a_pair_of_normals_is_two_single_draws_across_block_ends() -> None:
    a, b = Normals(np.random.default_rng(3)), Normals(np.random.default_rng(3))
    singles, pairs = [], []
    for k in range(1500):  # past the first block of 1024, and with odd offsets
        if k % 7 == 0:
            singles.append(a.next())
            pairs.append(b.next())
        singles.extend((a.next(), a.next()))
        pairs.extend(b.pair())
    assert pairs == singles
