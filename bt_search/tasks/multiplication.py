"""The paper's abstract task "multiplication of conditions" (Sec. V-B).

Conditions ``0..3`` and actions ``0..6`` by default. For every subset of true conditions
the tree is ticked once with every action returning RUNNING; the first action ticked is the
one chosen; the correct action is the product of the true conditions (1 when none is true).
The reward is the fraction of subsets answered correctly (optimum 1.0). No groups (one group
holds everything) and no default action. The task is deterministic: the seed is ignored.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from bt_search.grammar.groups import Group
from bt_search.runtime.leaf import Leaf, Status
from bt_search.runtime.runner import build_runner
from bt_search.sections import Section, describe
from bt_search.tasks.base import EpisodeResult
from bt_search.tree.model import Kind, Tree, parse

_PARAMS = ("conditions", "actions")


@dataclass
class _World:
    true: frozenset[int] = frozenset()
    chosen: int | None = None


class _Condition:
    def __init__(self, world: _World, value: int):
        self.world, self.value = world, value

    def tick(self) -> Status:
        return Status.SUCCESS if self.value in self.world.true else Status.FAILURE

    def halt(self) -> None:
        return None


class _Action:
    def __init__(self, world: _World, value: int):
        self.world, self.value = world, value

    def tick(self) -> Status:
        if self.world.chosen is None:
            self.world.chosen = self.value
        return Status.RUNNING

    def halt(self) -> None:
        return None


class MultiplicationTask:
    """The multiplication-of-conditions task; see the module docstring."""

    def __init__(self, conditions: tuple[int, ...] = (0, 1, 2, 3),
                 actions: tuple[int, ...] = (0, 1, 2, 3, 4, 5, 6)):
        self.conditions = conditions
        self.actions = actions
        self._groups = (Group("all", tuple(map(str, actions)), tuple(map(str, conditions))),)
        self._subsets = [
            frozenset(s)
            for n in range(len(conditions) + 1)
            for s in itertools.combinations(conditions, n)
        ]

    @property
    def groups(self) -> tuple[Group, ...]:
        return self._groups

    @property
    def default_action(self) -> str | None:
        return None

    @property
    def manual_tree(self) -> Tree | None:
        return None

    def correct_action(self, true: frozenset[int]) -> int:
        return math.prod(true) if true else 1

    def optimal_tree(self) -> Tree | None:
        """A tree scoring 1.0 for the default conditions and actions, else None."""
        if self.conditions != (0, 1, 2, 3) or self.actions != (0, 1, 2, 3, 4, 5, 6):
            return None
        return parse("? ( -> ( (0) [0] ) -> ( (2) (3) [6] ) -> ( (2) [2] ) -> ( (3) [3] ) "
                     "-> ( ! ( (2) ) [1] ) )")

    def episode(self, tree: Tree, seed: int = 0, runtime: str = "fast") -> EpisodeResult:
        world = _World()

        def factory(kind: Kind, name: str) -> Leaf:
            if kind is Kind.CONDITION:
                return _Condition(world, int(name))
            return _Action(world, int(name))

        runner = build_runner(tree, factory, runtime)
        correct = 0
        for true in self._subsets:
            world.true, world.chosen = true, None
            runner.tick()
            correct += world.chosen == self.correct_action(true)
        runner.halt()
        return EpisodeResult(correct / len(self._subsets), runner.activated(),
                             {"correct": float(correct), "cases": float(len(self._subsets))})


def read_params(s: Section) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The conditions and actions from the ``task_params`` section ``s``."""
    return (s.int_list("conditions", (0, 1, 2, 3), doc="the condition numbers"),
            s.int_list("actions", (0, 1, 2, 3, 4, 5, 6), doc="the action numbers"))


def make_task(params: Mapping[str, object]) -> MultiplicationTask:
    """Factory for the registry. ``task_params``: ``conditions`` (default [0, 1, 2, 3]) and
    ``actions`` (default [0, 1, ..., 6]), lists of distinct non-negative integers."""
    return MultiplicationTask(*read_params(Section(params, "task_params", _PARAMS)))


def params_schema() -> dict[str, Any]:
    """The JSON Schema of ``task_params`` (:func:`read_params` in describe mode)."""
    return describe(read_params, "task_params", _PARAMS)
