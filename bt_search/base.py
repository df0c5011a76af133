"""Types shared across bt_search: statuses, leaves, groups, episode results, the Task protocol.

This module holds no logic, only the contracts between the learner, the runtimes and the
domains (the marine simulator, the multiplication task, or a third-party simulator).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol, runtime_checkable

from bt_search.tree import Kind, Path, Tree


class Status(Enum):
    """What a tick returns. Conditions return SUCCESS or FAILURE only."""

    SUCCESS = "SUCCESS"
    FAILURE = "FAILURE"
    RUNNING = "RUNNING"


@runtime_checkable
class Leaf(Protocol):
    """The logic of one action or condition node, shared by every runtime.

    ``tick`` is called each time the node is reached. ``halt`` is called when the node
    returned RUNNING on an earlier tick and is no longer reached (it was pre-empted); it is
    never called on a leaf that is not running. A leaf that needs to know whether it starts
    afresh keeps that itself: it is fresh unless its previous tick returned RUNNING and no
    halt came since (exactly py_trees' ``initialise`` rule).
    """

    def tick(self) -> Status: ...

    def halt(self) -> None: ...


LeafFactory = Callable[[Kind, str], Leaf]
"""Makes the logic for one leaf node: ``factory(Kind.ACTION, "disarm")``. Called once per node."""


@dataclass(frozen=True)
class Group:
    """A group of related actions and conditions (the paper's g = [A_g, C_g])."""

    name: str
    actions: tuple[str, ...]
    conditions: tuple[str, ...] = ()


@dataclass(frozen=True)
class EpisodeResult:
    """The return of one episode, which nodes were ticked in it, and task-specific figures."""

    reward: float
    activated: frozenset[Path]
    info: Mapping[str, float] = field(default_factory=dict)


@runtime_checkable
class Task(Protocol):
    """A domain the learner can learn trees for.

    ``groups`` and ``default_action`` describe the robot's capabilities;
    ``episode(tree, seed, runtime)`` simulates one episode with the given world seed and
    returns its reward. The same (tree, seed) must give the same result every time.
    ``runtime`` is ``"fast"`` (the compiled runtime) or ``"py_trees"`` (the reference).
    """

    @property
    def groups(self) -> tuple[Group, ...]: ...

    @property
    def default_action(self) -> str | None: ...

    @property
    def manual_tree(self) -> Tree | None: ...

    def episode(self, tree: Tree, seed: int, runtime: str = "fast") -> EpisodeResult: ...


TaskFactory = Callable[[Mapping[str, object]], Task]
"""Builds a task from the scenario's ``task_params`` (validated by the factory)."""
