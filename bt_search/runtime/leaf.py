"""The leaf contract shared by every runtime: statuses, the Leaf protocol, leaf factories."""

from __future__ import annotations

from collections.abc import Callable
from enum import Enum
from typing import Protocol, runtime_checkable

from bt_search.tree.model import Kind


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
