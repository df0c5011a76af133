"""A scenario as a *family* of worlds: the keys given as ranges, and drawing one world's values.

A layout key (zone positions and radii, the current's speed, direction, shear and vortices,
entity counts) may be a number (fixed: every world has it) or a range ``[lo, hi]`` that each
world seed draws from, uniformly (integers: each whole number in ``[lo, hi]`` equally
likely). A zone's region is its ``x`` and ``y`` ranges (a rectangle). While the parameters
are read, :class:`Ranges` collects every ranged key as a :class:`Drawn`; the family's own
:class:`~marine_sim.params.MarineParams` hold the middle of each range (integers rounded
down) and list the ranged keys in ``family``. :func:`draw` gives one world's parameters:
every ranged key replaced by a value drawn from the generator, in reading order, and
``family`` empty. A family without ranges draws nothing: its worlds' parameters are its own.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

__all__ = ["Drawn", "Ranges", "draw", "worst_case"]

T = TypeVar("T")


@dataclass(frozen=True)
class Drawn:
    """One ranged key: its path in the parameters (attribute names; a vortex by its index),
    its range and whether it is a whole number."""

    path: tuple[str | int, ...]
    lo: float
    hi: float
    integer: bool = False

    @property
    def middle(self) -> float:
        """The family's own value: the middle of the range (integers rounded down)."""
        mid = 0.5 * (self.lo + self.hi)
        return float(math.floor(mid)) if self.integer else mid

    @property
    def mean(self) -> float:
        """The expected drawn value."""
        return 0.5 * (self.lo + self.hi)


class Ranges:
    """Collects the ranged keys while a section is read."""

    def __init__(self) -> None:
        self.items: list[Drawn] = []

    def take(self, path: tuple[str | int, ...], span: tuple[float, float],
             integer: bool = False) -> float:
        """The family's value of a key read as ``span`` = ``(lo, hi)``; a range (lo < hi) is
        recorded under ``path``."""
        lo, hi = span
        if lo == hi:
            return lo
        d = Drawn(path, lo, hi, integer)
        self.items.append(d)
        return d.middle

    def mean(self, path: tuple[str | int, ...], value: float) -> float:
        """The expected value of the key at ``path`` (``value`` when it is fixed)."""
        for d in self.items:
            if d.path == path:
                return d.mean
        return value


def _replaced(obj: Any, values: dict[Any, Any]) -> Any:
    """``obj`` with the keys of ``values`` replaced: a nested dict replaces keys inside the
    field (a tuple's item by its index); each dataclass is replaced once, with all of its
    new fields together (:func:`_set` for many paths)."""
    if isinstance(obj, tuple):
        items = list(obj)
        for head, v in values.items():
            items[int(head)] = _replaced(items[int(head)], v) if isinstance(v, dict) else v
        return tuple(items)
    return dataclasses.replace(obj, **{
        str(head): _replaced(getattr(obj, str(head)), v) if isinstance(v, dict) else v
        for head, v in values.items()})


def _set(obj: Any, pairs: list[tuple[tuple[str | int, ...], Any]]) -> Any:
    """``obj`` with the key at each ``path`` of ``pairs`` set to its value (in order: a later
    value of the same path wins)."""
    values: dict[Any, Any] = {}
    for path, value in pairs:
        node = values
        for key in path[:-1]:
            node = node.setdefault(key, {})
        node[path[-1]] = value
    return _replaced(obj, values)


def _get(obj: Any, path: tuple[str | int, ...]) -> Any:
    for key in path:
        obj = obj[int(key)] if isinstance(obj, tuple) else getattr(obj, str(key))
    return obj


def draw(params: T, family: tuple[Drawn, ...], rng: np.random.Generator) -> T:
    """``params`` with every key of ``family`` drawn from ``rng`` (in ``family`` order) and
    its ``family`` field emptied; ``params`` itself when ``family`` is empty (no draws)."""
    if not family:
        return params
    pairs: list[tuple[tuple[str | int, ...], Any]] = []
    for d in family:
        value: Any = (int(rng.integers(int(d.lo), int(d.hi) + 1)) if d.integer
                      else float(rng.uniform(d.lo, d.hi)))
        if d.integer and isinstance(_get(params, d.path), float):
            value = float(value)
        pairs.append((d.path, value))
    pairs.append((("family",), ()))
    out: T = _set(params, pairs)
    return out


def worst_case(params: T, family: tuple[Drawn, ...], prefix: tuple[str, ...]) -> T:
    """``params`` with every ranged key under ``prefix`` set to the end of its range that is
    largest in magnitude (for bounds such as the current's worst-case speed)."""
    pairs = [(d.path, d.lo if abs(d.lo) > abs(d.hi) else d.hi) for d in family
             if d.path[:len(prefix)] == prefix]
    out: T = _set(params, pairs) if pairs else params
    return out
