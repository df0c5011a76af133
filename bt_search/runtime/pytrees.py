"""Turning our trees into py_trees behaviours: the reference runtime users run and render.

Fallback becomes ``py_trees.composites.Selector(memory=False)``, sequence
``Sequence(memory=False)``, not ``py_trees.decorators.Inverter``; each leaf is a
:class:`LeafBehaviour` around the task's :class:`~bt_search.runtime.leaf.Leaf` logic. An
:class:`ActivationVisitor` records every node ticked over a whole episode.
"""

from __future__ import annotations

import uuid

import py_trees

from bt_search.runtime.leaf import Leaf, LeafFactory, Status
from bt_search.tree.model import Kind, Path, Tree

_TO_PY_TREES = {
    Status.SUCCESS: py_trees.common.Status.SUCCESS,
    Status.FAILURE: py_trees.common.Status.FAILURE,
    Status.RUNNING: py_trees.common.Status.RUNNING,
}
_FROM_PY_TREES = {v: k for k, v in _TO_PY_TREES.items()}


class LeafBehaviour(py_trees.behaviour.Behaviour):
    """A py_trees leaf driving one :class:`~bt_search.runtime.leaf.Leaf`."""

    def __init__(self, name: str, kind: Kind, leaf: Leaf):
        super().__init__(name=name)
        self.kind = kind
        self.leaf = leaf

    def update(self) -> py_trees.common.Status:
        return _TO_PY_TREES[self.leaf.tick()]

    def terminate(self, new_status: py_trees.common.Status) -> None:
        # py_trees calls terminate on every move to SUCCESS/FAILURE and on resets; only a
        # RUNNING behaviour stopped with INVALID is a real pre-emption.
        running, invalid = py_trees.common.Status.RUNNING, py_trees.common.Status.INVALID
        if self.status == running and new_status == invalid:
            self.leaf.halt()


class ActivationVisitor(py_trees.visitors.VisitorBase):
    """Collects the ids of every behaviour ticked, over all ticks (not just the last)."""

    def __init__(self) -> None:
        super().__init__(full=False)
        self.ticked: set[uuid.UUID] = set()

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        self.ticked.add(behaviour.id)


def to_py_trees(
    tree: Tree, factory: LeafFactory
) -> tuple[py_trees.behaviour.Behaviour, dict[uuid.UUID, Path]]:
    """Build fresh py_trees behaviours for ``tree``; also return each behaviour's path.

    No recursion: the leaves are made in pre-order, then every parent after its children.
    """
    nodes = list(tree.nodes())
    built: dict[Path, py_trees.behaviour.Behaviour] = {
        path: LeafBehaviour(node.name, node.kind, factory(node.kind, node.name))
        for path, node in nodes if node.kind.is_leaf}
    for path, node in reversed(nodes):
        kind = node.kind
        if kind.is_leaf:
            continue
        children = [built[(*path, i)] for i in range(len(node.children))]
        b: py_trees.behaviour.Behaviour
        if kind is Kind.NOT:
            b = py_trees.decorators.Inverter(name="!", child=children[0])
        elif kind is Kind.FALLBACK:
            b = py_trees.composites.Selector(name="?", memory=False, children=children)
        else:
            b = py_trees.composites.Sequence(name="->", memory=False, children=children)
        built[path] = b
    return built[()], {b.id: path for path, b in built.items()}


class PyTreesRunner:
    """The reference runtime: a ``py_trees.trees.BehaviourTree`` with an activation visitor."""

    def __init__(self, tree: Tree, factory: LeafFactory):
        self.root, self._paths = to_py_trees(tree, factory)
        self.tree = py_trees.trees.BehaviourTree(self.root)
        self._visitor = ActivationVisitor()
        self.tree.visitors.append(self._visitor)

    def tick(self) -> Status:
        self.tree.tick()
        return _FROM_PY_TREES[self.root.status]

    def halt(self) -> None:
        self.root.stop(py_trees.common.Status.INVALID)

    def activated(self) -> frozenset[Path]:
        return frozenset(self._paths[i] for i in self._visitor.ticked)


class _DummyLeaf:
    def tick(self) -> Status:
        return Status.FAILURE

    def halt(self) -> None:
        return None


def py_trees_drawing(tree: Tree) -> str:
    """``py_trees.display.unicode_tree`` of the py_trees behaviours ``tree`` converts to."""
    root, _ = to_py_trees(tree, lambda kind, name: _DummyLeaf())
    return str(py_trees.display.unicode_tree(root))
