"""A world stream made without numpy's ``SeedSequence`` (:mod:`marine_sim.dynamics.seeding`)
is the stream numpy makes with it: the same seed words for seeds over the whole 64-bit range
and past it, the same draws, and numpy's own answers where it is asked something else."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from marine_sim.dynamics import streams
from marine_sim.dynamics.seeding import Seeded, pcg64_seed, stream


def _numpy(seed: int, k: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(k,)))


@settings(max_examples=400, deadline=None)
@given(st.one_of(st.integers(0, 2**64 - 1), st.integers(0, 2**200), st.integers(0, 300)),
       st.one_of(st.integers(0, 8), st.integers(0, 2**70)))
def test_the_seed_words_and_the_draws_are_numpys(seed: int, k: int) -> None:
    want = np.random.SeedSequence(seed, spawn_key=(k,)).generate_state(4, np.uint64)
    assert pcg64_seed(seed, k) == want.tolist()
    assert stream(seed, k).random(6).tolist() == _numpy(seed, k).random(6).tolist()
    assert stream(seed, k).integers(0, 10**9, 6).tolist() == \
        _numpy(seed, k).integers(0, 10**9, 6).tolist()


def test_the_world_streams_are_numpys_on_either_build() -> None:
    for seed in (0, 1, 100000, 2**40 + 3, 2**63 + 11):
        for k in range(5):
            assert streams.stream(seed, k).random(4).tolist() == _numpy(seed, k).random(4).tolist()


def test_other_requests_get_numpys_own_answer() -> None:
    for n, dtype in ((4, np.uint32), (8, np.uint64), (3, "uint64"), (4, "u8")):
        want = np.random.SeedSequence(77, spawn_key=(2,)).generate_state(n, dtype)
        got = Seeded(77, 2).generate_state(n, dtype)
        assert got.dtype == want.dtype and got.tolist() == want.tolist()


def test_a_negative_seed_is_refused_as_numpy_refuses_it() -> None:
    with pytest.raises(ValueError) as ours:
        stream(-1, 0)
    with pytest.raises(ValueError) as theirs:
        np.random.SeedSequence(-1)
    assert str(ours.value) == str(theirs.value)


def test_a_stream_copies_and_pickles_mid_way_as_numpys_does() -> None:
    g = stream(12345, 3)
    g.random(10)
    twins = [copy.deepcopy(g), pickle.loads(pickle.dumps(g))]
    want = g.random(5).tolist()
    assert want == _numpy(12345, 3).random(15)[10:].tolist()
    assert [t.random(5).tolist() for t in twins] == [want, want]
