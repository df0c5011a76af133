"""The random streams of a world seed, and uniform numbers drawn from a stream in blocks.

``numpy.random.SeedSequence(seed).spawn(5)`` gives the layout, sensor, random-walk, family and
navigation streams of world ``seed`` (a child depends only on its index, so a stream added
at the end leaves the others' draws alone); there is no global random state.
"""

from __future__ import annotations

import numpy as np
from mypy_extensions import mypyc_attr

from marine_sim.dynamics import seeding

__all__ = ["Normals", "Uniforms", "family_stream", "navigation_stream", "stream", "streams"]

_BLOCK = 1024
LAYOUT, SENSOR, WALK, FAMILY, NAVIGATION = range(5)
"""The streams' indices among the children of ``SeedSequence(seed)``."""


def stream(seed: int, k: int) -> np.random.Generator:
    """The generator of child ``k`` of ``SeedSequence(seed)`` (made directly: the child is
    the ``SeedSequence`` of the same entropy and spawn key ``(k,)``, the one
    ``SeedSequence(seed).spawn(k + 1)[k]`` builds, without building the others; compiled,
    without the ``SeedSequence`` either: :func:`marine_sim.dynamics.seeding.stream`)."""
    return seeding.stream(seed, k)


def streams(seed: int) -> tuple[np.random.Generator, np.random.Generator, np.random.Generator]:
    """The layout, sensor and random-walk generators of world ``seed``."""
    return stream(seed, LAYOUT), stream(seed, SENSOR), stream(seed, WALK)


def family_stream(seed: int) -> np.random.Generator:
    """The generator world ``seed`` draws its ranged parameters from (the fourth child of
    ``SeedSequence(seed)``, so the other three streams are those of :func:`streams`)."""
    return stream(seed, FAMILY)


def navigation_stream(seed: int) -> np.random.Generator:
    """The generator world ``seed``'s navigation errors are drawn from (the fifth child of
    ``SeedSequence(seed)``: :mod:`marine_sim.dynamics.navigation`)."""
    return stream(seed, NAVIGATION)


@mypyc_attr(allow_interpreted_subclasses=True)
class _Blocks:
    """Numbers from a generator, drawn ``_BLOCK`` at a time by ``draw(rng, n)``."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self._buf: list[float] = []
        self._i = 0

    @staticmethod
    def draw(rng: np.random.Generator, n: int) -> np.ndarray:
        raise NotImplementedError

    def next(self) -> float:
        if self._i >= len(self._buf):
            self._buf = self.draw(self.rng, _BLOCK).tolist()
            self._i = 0
        u = self._buf[self._i]
        self._i += 1
        return u

    def pair(self) -> tuple[float, float]:
        """The next two numbers (``(next(), next())``)."""
        i = self._i
        if i + 2 <= len(self._buf):
            self._i = i + 2
            buf = self._buf
            return buf[i], buf[i + 1]
        return self.next(), self.next()


@mypyc_attr(allow_interpreted_subclasses=True)
class Uniforms(_Blocks):
    """Uniform [0, 1) numbers from a generator, drawn in blocks."""

    @staticmethod
    def draw(rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.random(n)


@mypyc_attr(allow_interpreted_subclasses=True)
class Normals(_Blocks):
    """Standard normal numbers from a generator, drawn in blocks."""

    @staticmethod
    def draw(rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.standard_normal(n)
