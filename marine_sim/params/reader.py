"""Reading one mapping of ``task_params``: typed values with defaults, errors naming the key.

Every section parser of :mod:`marine_sim.params` reads through a :class:`Section`::

    s = Section(task_params.get("vehicle"), "task_params.vehicle", ("mass", "max_speed"))
    s.positive("mass", 150.0)      # ScenarioError "task_params.vehicle.mass: ..." if bad
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from bt_search.checks import (
    check_int,
    check_keys,
    check_mapping,
    check_number,
    check_probability,
    check_str,
    show,
    type_name,
)
from bt_search.errors import ScenarioError

__all__ = ["ROOT", "Section", "distribution"]

ROOT = "task_params"
"""The key path of the whole mapping, at the start of every error message."""


class Section:
    """One mapping at key path ``where`` (None: empty), rejecting keys not in ``allowed``.

    Each getter returns the default when the key is absent and raises
    :class:`~bt_search.errors.ScenarioError` naming ``where.key`` when the value is bad.
    """

    def __init__(self, value: object, where: str, allowed: Sequence[str]):
        self.where = where
        self.data: Mapping[str, Any] = {} if value is None else check_mapping(value, where)
        check_keys(self.data, allowed, where)

    def path(self, key: str) -> str:
        """The key path of ``key`` in this section."""
        return f"{self.where}.{key}"

    def has(self, key: str) -> bool:
        return key in self.data

    def num(self, key: str, default: float, *, minimum: float | None = 0.0,
            maximum: float | None = None, positive: bool = False) -> float:
        """A number in ``[minimum, maximum]`` (None: unbounded; ``positive``: > minimum)."""
        if key not in self.data:
            return default
        return float(check_number(self.data[key], self.path(key), minimum=minimum,
                                  maximum=maximum, exclusive_minimum=positive))

    def positive(self, key: str, default: float) -> float:
        """A number > 0."""
        return self.num(key, default, minimum=0.0, positive=True)

    def prob(self, key: str, default: float) -> float:
        """A probability in [0, 1]."""
        if key not in self.data:
            return default
        return check_probability(self.data[key], self.path(key))

    def count(self, key: str, default: int, minimum: int = 0, maximum: int = 10_000) -> int:
        """An integer in ``[minimum, maximum]``."""
        if key not in self.data:
            return default
        return check_int(self.data[key], self.path(key), minimum=minimum, maximum=maximum)

    def choice(self, key: str, default: str, choices: Sequence[str]) -> str:
        """One of ``choices`` (a string)."""
        if key not in self.data:
            return default
        return check_str(self.data[key], self.path(key), choices)

    def span(self, key: str, default: float, *, minimum: float | None = 0.0,
             maximum: float | None = None, positive: bool = False,
             integer: bool = False) -> tuple[float, float]:
        """A value or a range: a number (returned as ``(v, v)``) or a list ``[lo, hi]`` with
        ``lo <= hi``, each in ``[minimum, maximum]`` (``positive``: > minimum; ``integer``:
        whole numbers) -- a world seed draws a ranged value uniformly from it."""
        if key not in self.data:
            return (default, default)
        value, where = self.data[key], self.path(key)
        if not isinstance(value, list):
            v = float(check_number(value, where, minimum=minimum, maximum=maximum,
                                   exclusive_minimum=positive, integer=integer))
            return (v, v)
        if len(value) != 2:
            raise ScenarioError(f"{where}: expected a number or a range [lo, hi], got "
                                f"{type_name(value)} {show(value)}")
        lo, hi = (float(check_number(v, f"{where}[{i}]", minimum=minimum, maximum=maximum,
                                     exclusive_minimum=positive, integer=integer))
                  for i, v in enumerate(value))
        if lo > hi:
            raise ScenarioError(f"{where}: expected a range [lo, hi] with lo <= hi, got "
                                f"{show(value)}")
        return (lo, hi)

    def section(self, key: str, allowed: Sequence[str]) -> Section:
        """The mapping under ``key`` (empty when absent)."""
        return Section(self.data.get(key), self.path(key), allowed)


def distribution(value: object, where: str, names: Sequence[str]) -> tuple[float, ...]:
    """A mapping giving a probability for every one of ``names`` (no more, no fewer), summing
    to 1; the probabilities in ``names`` order."""
    section = Section(value, where, names)
    missing = [n for n in names if n not in section.data]
    if missing:
        raise ScenarioError(f"{where}: missing {', '.join(missing)}: give a probability for each "
                            f"of {', '.join(names)}")
    probs = tuple(section.prob(n, 0.0) for n in names)
    if abs(sum(probs) - 1.0) > 1e-6:
        raise ScenarioError(f"{where}: probabilities must sum to 1, got {sum(probs):.6g}")
    return probs
