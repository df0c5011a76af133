"""A world stream's seed, computed directly: what ``numpy.random.SeedSequence(seed,
spawn_key=(k,))`` hands a ``PCG64``, without the ``SeedSequence``.

A world builds five generators (:mod:`marine_sim.dynamics.streams`), three of them for every
episode, and numpy's ``SeedSequence`` spends most of a generator's making (tens of
microseconds) in its Python-level array handling around a few dozen 32-bit multiplications.
:func:`pcg64_seed` does those multiplications on integers: numpy's hash (``mix_entropy`` and
``generate_state`` of ``numpy/random/bit_generator.pyx``, a documented, stable algorithm:
the same seed gives the same stream across numpy versions), for a non-negative ``seed`` and
one spawn index, pool size 4. :class:`Seeded` passes the four 64-bit words to ``PCG64``
through numpy's ``ISeedSequence`` interface, so the bit generator seeds itself as it does
from the ``SeedSequence``. ``tests/marine_sim/test_seeding.py`` holds the words and the draws
equal to numpy's own for seeds over the whole 64-bit range.
"""

from __future__ import annotations

from typing import Any, Final, cast

import numpy as np
from mypy_extensions import mypyc_attr

__all__ = ["Seeded", "pcg64_seed", "stream"]

_MASK: Final = 0xFFFFFFFF
_INIT_A: Final = 0x43B0D7E5
_MULT_A: Final = 0x931E8875
_INIT_B: Final = 0x8B51F9DD
_MULT_B: Final = 0x58F38DED
_MIX_L: Final = 0xCA01F9DD
_MIX_R: Final = 0x4973F715
_POOL: Final = 4


def _words(value: int) -> list[int]:
    """``value`` >= 0 as 32-bit words, least significant first (``[0]`` for 0)."""
    out = [value & _MASK]
    value >>= 32
    while value:
        out.append(value & _MASK)
        value >>= 32
    return out


def _mul(a: int, b: int) -> int:
    """``a * b`` modulo 2**32 (``a``, ``b`` < 2**32), from products of 16-bit halves: the
    compiled code multiplies small integers in place only below 2**30, a full product would
    spill into a Python long."""
    al, bl = a & 0xFFFF, b & 0xFFFF
    return (al * bl + (((a >> 16) * bl + al * (b >> 16)) << 16)) & _MASK


def _mix(x: int, y: int) -> int:
    r = (_mul(_MIX_L, x) - _mul(_MIX_R, y)) & _MASK
    return r ^ (r >> 16)


def _hashmix(value: int, const: int) -> tuple[int, int]:
    """numpy's ``hashmix`` of ``value`` with the running multiplier ``const``: the hash and
    the multiplier after it."""
    value ^= const
    const = _mul(const, _MULT_A)
    value = _mul(value, const)
    return value ^ (value >> 16), const


def pcg64_seed(seed: int, k: int) -> list[int]:
    """The four 64-bit words ``SeedSequence(seed, spawn_key=(k,)).generate_state(4,
    numpy.uint64)`` gives (``seed``, ``k`` >= 0)."""
    run = _words(seed)
    if len(run) < _POOL:  # a spawn key pads the entropy to the pool's size
        run += [0] * (_POOL - len(run))
    entropy = run + _words(k)
    const = _INIT_A
    pool: list[int] = []
    for i in range(_POOL):
        v, const = _hashmix(entropy[i] if i < len(entropy) else 0, const)
        pool.append(v)
    for src in range(_POOL):
        for dst in range(_POOL):
            if src != dst:
                v, const = _hashmix(pool[src], const)
                pool[dst] = _mix(pool[dst], v)
    for src in range(_POOL, len(entropy)):
        for dst in range(_POOL):
            v, const = _hashmix(entropy[src], const)
            pool[dst] = _mix(pool[dst], v)
    const = _INIT_B
    state: list[int] = []
    for i in range(8):
        v = pool[i % _POOL] ^ const
        const = _mul(const, _MULT_B)
        v = _mul(v, const)
        state.append(v ^ (v >> 16))
    return [state[2 * i] | (state[2 * i + 1] << 32) for i in range(4)]


@mypyc_attr(native_class=False)  # registered with numpy's ISeedSequence: a plain class
class Seeded:
    """The seed of one stream, as numpy's bit generators take a ``SeedSequence``: they ask
    only for :meth:`generate_state` (``PCG64`` for four 64-bit words)."""

    def __init__(self, seed: int, k: int) -> None:
        self.seed = seed
        self.k = k

    def generate_state(self, n_words: int, dtype: Any = np.uint32) -> np.ndarray:
        if n_words != 4 or (dtype is not np.uint64 and np.dtype(dtype) != np.uint64):
            # not PCG64's request: numpy's own answer
            return np.random.SeedSequence(self.seed, spawn_key=(self.k,)).generate_state(
                n_words, dtype)
        return np.array(pcg64_seed(self.seed, self.k), dtype=np.uint64)


np.random.bit_generator.ISeedSequence.register(Seeded)


_COMPILED = not __file__.endswith(".py")
"""This module runs compiled: its hash is then far cheaper than numpy's ``SeedSequence`` (in
Python it is dearer, and :func:`stream` leaves the seeding to numpy)."""


def stream(seed: int, k: int) -> np.random.Generator:
    """The generator of ``numpy.random.default_rng(numpy.random.SeedSequence(seed,
    spawn_key=(k,)))``, the same draws; compiled, made without the ``SeedSequence``."""
    if not _COMPILED or seed < 0:  # numpy's seeding (a negative seed: its own message)
        return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(k,)))
    # numpy's stubs name SeedSequence; the bit generator takes any ISeedSequence
    return np.random.Generator(np.random.PCG64(cast(Any, Seeded(seed, k))))
